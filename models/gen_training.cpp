#include "models/gen_training.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace xmogen {

namespace {

// MaskGIT/MARDM's split of the masked tokens: 10% noise, 88% [M], 2% kept.
constexpr double kNoiseFraction = 0.10;
constexpr double kKeepFraction = 0.02;

bool isFrozen(torch::nn::Module& module) {
  if (module.is_training()) return false;
  for (const torch::Tensor& p : module.parameters())
    if (p.requires_grad()) return false;
  return true;
}

// (B, L) bool: per row max(1, ceil(cos(pi/2 u) L_b)) of its L_b valid positions, chosen
// uniformly (padding gets keys above every valid key, so it sorts last and is never chosen).
torch::Tensor drawMask(const torch::Tensor& valid, const torch::Tensor& lengths,
                       torch::Generator& rng) {
  const int64_t batch = valid.size(0), length = valid.size(1);
  const torch::Tensor u = torch::rand({batch}, rng);
  const torch::Tensor counts = torch::minimum(
      torch::ceil(torch::cos(u * (M_PI / 2)) * lengths).clamp_min(1).to(torch::kInt64), lengths);
  const torch::Tensor keys =
      torch::rand({batch, length}, rng).masked_fill(valid.logical_not(), 2.0);
  const torch::Tensor order = keys.argsort(/*dim=*/1, /*descending=*/false);
  const torch::Tensor first = torch::arange(length).unsqueeze(0) < counts.unsqueeze(1);
  return torch::zeros({batch, length}, torch::kBool).scatter(1, order, first);
}

}  // namespace

GeneratorLoss generatorLoss(XMoGenGenerator& generator, Mcm& mcm, const torch::Tensor& latents,
                            const torch::Tensor& tpose, const TextFeatures& text,
                            const torch::Tensor& bones, const ModelConfig& config,
                            torch::Generator& rng, const torch::Tensor& no_text,
                            const torch::Tensor& valid_in) {
  const int64_t d = generator->latentDim();
  if (!latents.defined() || latents.dim() != 3 || latents.size(2) != d || latents.size(1) < 1)
    throw std::invalid_argument("generatorLoss: expected latents of shape (B, L, " +
                                std::to_string(d) + ")");
  const int64_t batch = latents.size(0), length = latents.size(1);
  if (!bones.defined() || bones.sizes() != torch::IntArrayRef({batch, kNumBones}))
    throw std::invalid_argument("generatorLoss: expected bones of shape (" + std::to_string(batch) +
                                ", 24)");
  if (!isFrozen(*mcm))
    throw std::invalid_argument(
        "generatorLoss: the MCM must be frozen (eval mode, requires_grad false: freezeModule)");
  const torch::Tensor valid =
      valid_in.defined() ? valid_in : torch::ones({batch, length}, torch::kBool);
  if (valid.scalar_type() != torch::kBool || valid.sizes() != torch::IntArrayRef({batch, length}))
    throw std::invalid_argument("generatorLoss: expected a bool valid mask of shape (" +
                                std::to_string(batch) + ", " + std::to_string(length) + ")");
  const torch::Tensor lengths = valid.sum(1);
  if (!torch::equal(valid, torch::arange(length).unsqueeze(0) < lengths.unsqueeze(1)) ||
      lengths.min().item<int64_t>() < 1)
    throw std::invalid_argument(
        "generatorLoss: the valid mask must mark each row's first L_b >= 1 positions only");

  // Draws in a fixed order: mask, corruption kind, noise tokens, condition drop, flow draws.
  const torch::Tensor masked = drawMask(valid, lengths, rng);
  const torch::Tensor kind = torch::rand({batch, length}, rng);
  const torch::Tensor noise_tokens = torch::randn({batch, length, d}, rng);
  torch::Tensor drop = torch::rand({batch}, rng) < config.mtrans.cond_drop;
  if (no_text.defined()) drop = drop.logical_or(no_text);

  const torch::Tensor noised = masked.logical_and(kind < kNoiseFraction);
  const torch::Tensor with_m =
      masked.logical_and(kind >= kNoiseFraction).logical_and(kind < 1.0 - kKeepFraction);
  const torch::Tensor input = torch::where(noised.unsqueeze(-1), noise_tokens, latents);
  const torch::Tensor h = generator->hidden(input, with_m, tpose, generator->encodeText(text, drop),
                                            valid_in.defined() ? valid : torch::Tensor());

  // Every masked token, `draws` times; the hidden states are repeated, not recomputed.
  const int64_t draws = config.flow.draws;
  const torch::Tensor h_masked = h.index({masked});  // (N, width), row-major over (B, L)
  const torch::Tensor z = latents.index({masked});   // (N, d)
  const int64_t n = z.size(0);
  const torch::Tensor tau = torch::rand({draws * n}, rng);
  const torch::Tensor noise = torch::randn({draws * n, d}, rng);
  const torch::Tensor z_rep = z.repeat({draws, 1});
  const torch::Tensor z_tau = (1 - tau).unsqueeze(1) * noise + tau.unsqueeze(1) * z_rep;
  const torch::Tensor v = generator->velocity(z_tau, tau, h_masked.repeat({draws, 1}));

  GeneratorLoss out;
  out.flow = torch::mse_loss(v, z_rep - noise);
  if (config.flow.guide_weight > 0) {
    const torch::Tensor estimate =
        z_tau.slice(0, 0, n) + (1 - tau.slice(0, 0, n)).unsqueeze(1) * v.slice(0, 0, n);
    torch::Tensor zhat = latents.detach().clone();
    zhat.index_put_({masked}, estimate);  // autograd records the in-place write
    out.guide = mcm->loss(generator->denormalizeLatents(zhat), bones, lengths.to(torch::kInt64));
    out.total = out.flow + config.flow.guide_weight * out.guide;
  } else {
    out.guide = torch::zeros({});
    out.total = out.flow;
  }
  return out;
}

std::vector<torch::Tensor> clipLatents(MotionAe& ae, const MotionData& data) {
  torch::NoGradGuard no_grad;
  const bool was_training = ae->is_training();
  ae->eval();
  std::vector<torch::Tensor> out;
  for (size_t i = 0; i < data.size(); ++i)
    out.push_back(data.item(i).rows() < 4 ? torch::empty({0, 0})
                                          : ae->encode(data.wholeClip(i).features)[0]);
  if (was_training) ae->train();
  return out;
}

std::pair<torch::Tensor, torch::Tensor> latentStatistics(
    const std::vector<torch::Tensor>& latents) {
  std::vector<torch::Tensor> all;
  for (const torch::Tensor& z : latents)
    if (z.size(0) > 0) all.push_back(z);
  if (all.empty()) throw std::runtime_error("latentStatistics: no clip of at least 4 feature rows");
  const torch::Tensor z = torch::cat(all);
  return {z.mean(0), z.std(0, /*unbiased=*/false).clamp_min(1e-4)};
}

std::pair<torch::Tensor, torch::Tensor> latentStatistics(MotionAe& ae, const MotionData& data) {
  return latentStatistics(clipLatents(ae, data));
}

std::pair<int, int> captionTokens(const Caption& caption, int tokens) {
  if (!(caption.end_s > caption.start_s)) return {0, tokens};
  // Latent token i covers feature rows 4i..4i+3, row r describes frame r + 1 (20 fps).
  const auto token = [](double seconds) { return seconds * kFps / 4.0; };
  const int first = std::clamp(static_cast<int>(std::floor(token(caption.start_s))), 0, tokens - 1);
  const int end = std::clamp(static_cast<int>(std::ceil(token(caption.end_s))), first + 1, tokens);
  return {first, end};
}

ClipBatch sampleClipBatch(const std::vector<torch::Tensor>& latents, const MotionData& data,
                          const XMoGenGenerator& generator, int batch, int max_tokens,
                          torch::Generator& rng) {
  if (latents.size() != data.size())
    throw std::invalid_argument("sampleClipBatch: expected the latents of " +
                                std::to_string(data.size()) + " clips, got " +
                                std::to_string(latents.size()));
  if (batch < 1 || max_tokens < 1)
    throw std::runtime_error("sampleClipBatch: expected a positive batch and token cap, got " +
                             std::to_string(batch) + " and " + std::to_string(max_tokens));
  std::vector<int> eligible;
  for (size_t i = 0; i < latents.size(); ++i)
    if (latents[i].size(0) > 0) eligible.push_back(static_cast<int>(i));
  if (eligible.empty())
    throw std::runtime_error("sampleClipBatch: no clip of at least 4 feature rows");
  // One draw for the whole batch, in a fixed order per row: clip, window start, caption.
  const torch::Tensor u = torch::rand({batch, 3}, rng, torch::kFloat64);
  const auto ua = u.accessor<double, 2>();
  ClipBatch b;
  std::vector<torch::Tensor> rows, bones;
  int longest = 0;
  for (int k = 0; k < batch; ++k) {
    const int n = static_cast<int>(eligible.size());
    const int clip = eligible[std::min(n - 1, static_cast<int>(ua[k][0] * n))];
    const MotionItem& item = data.item(clip);
    const int tokens = static_cast<int>(latents[clip].size(0));
    const int captions = static_cast<int>(item.captions.size());
    const int caption =
        captions == 0 ? -1 : std::min(captions - 1, static_cast<int>(ua[k][2] * captions));
    // A caption of a time span (HumanML3D's "#1.5#3.0") describes those frames only: the window
    // is drawn inside them. Every zoo caption is of the whole clip.
    const auto [first, end] = caption < 0 ? std::pair<int, int>{0, tokens}
                                          : captionTokens(item.captions[caption], tokens);
    const int span = end - first;
    const int length = std::min(span, max_tokens);
    const int starts = span - length + 1;
    const int start = first + std::min(starts - 1, static_cast<int>(ua[k][1] * starts));
    b.clips.push_back(clip);
    b.starts.push_back(start);
    b.lengths.push_back(length);
    b.captions.push_back(caption);
    rows.push_back(latents[clip].narrow(0, start, length));
    bones.push_back(item.bones);
    longest = std::max(longest, length);
  }
  const int64_t d = latents[eligible[0]].size(1);
  b.latents = torch::zeros({batch, longest, d});
  b.valid = torch::zeros({batch, longest}, torch::kBool);
  for (int k = 0; k < batch; ++k) {
    b.latents[k].narrow(0, 0, b.lengths[k]).copy_(generator->normalizeLatents(rows[k]));
    b.valid[k].narrow(0, 0, b.lengths[k]).fill_(true);
  }
  b.bones = torch::stack(bones);
  return b;
}

std::vector<BodyPlan> speciesPlans(const MotionData& data, const SpeciesTable& species) {
  std::vector<BodyPlan> plans;
  for (const std::string& id : data.speciesIds()) {
    const Species* s = species.find(id);
    if (!s) throw std::runtime_error("speciesPlans: species '" + id + "' is not in the table");
    plans.push_back(s->plan);
  }
  return plans;
}

std::map<std::string, double> genTrainStep(GenTrainContext& ctx) {
  if (!ctx.text || !ctx.data || !ctx.generator || !ctx.ae || !ctx.mcm)
    throw std::invalid_argument("genTrainStep: the context lacks a model, the tower or the data");
  freezeModule(*ctx.ae);
  freezeModule(*ctx.mcm);
  const TrainConfig& train = ctx.config.train;
  if (ctx.latents.empty()) ctx.latents = clipLatents(ctx.ae, *ctx.data);
  const ClipBatch batch = sampleClipBatch(ctx.latents, *ctx.data, ctx.generator, train.batch,
                                          train.gen_max_frames / 4, ctx.rng);
  const int64_t rows = batch.size();

  std::vector<BodyPlan> plans;
  for (int64_t i = 0; i < rows; ++i)
    plans.push_back(ctx.plans.at(ctx.data->item(batch.clips[i]).species_index));
  const torch::Tensor tpose = tposeTensor(batch.bones, plans);

  // Captions of the rows that have one; the others get zeros, full padding and the null text.
  std::vector<std::string> captions;
  std::vector<int64_t> captioned;
  torch::Tensor no_text = torch::ones({rows}, torch::kBool);
  for (int64_t i = 0; i < rows; ++i) {
    if (batch.captions[i] < 0) continue;
    captions.push_back(ctx.data->item(batch.clips[i]).captions.at(batch.captions[i]).text);
    captioned.push_back(i);
    no_text[i] = false;
  }
  const int64_t width = ctx.text->width();
  TextFeatures text;
  if (captioned.size() == static_cast<size_t>(rows)) {
    text = ctx.text->encode(captions);
  } else {
    const TextFeatures some = captions.empty() ? TextFeatures{} : ctx.text->encode(captions);
    const int64_t words = captions.empty() ? 1 : some.words.size(1);
    text.sentence = torch::zeros({rows, width});
    text.words = torch::zeros({rows, words, width});
    text.padding = torch::ones({rows, words}, torch::kBool);
    if (!captions.empty()) {
      const torch::Tensor index = torch::tensor(captioned, torch::kInt64);
      text.sentence.index_copy_(0, index, some.sentence);
      text.words.index_copy_(0, index, some.words);
      text.padding.index_copy_(0, index, some.padding);
    }
  }

  ctx.generator->train();
  const GeneratorLoss loss = generatorLoss(ctx.generator, ctx.mcm, batch.latents, tpose, text,
                                           batch.bones, ctx.config, ctx.rng, no_text, batch.valid);
  loss.total.backward();
  const double total = loss.total.item<double>();
  if (!std::isfinite(total))
    throw std::runtime_error("generator training: the loss is not finite (" +
                             std::to_string(total) + "); lower the learning rate");
  return {
      {"loss", total}, {"flow", loss.flow.item<double>()}, {"guide", loss.guide.item<double>()}};
}

TrainHistory trainGenerator(XMoGenGenerator& generator, MotionAe& ae, Mcm& mcm,
                            const TextTower& text, const MotionData& data,
                            const std::vector<BodyPlan>& plans, const ModelConfig& config,
                            int steps, uint64_t seed) {
  if (steps <= 0)
    throw std::runtime_error("trainGenerator: expected a positive step count, got " +
                             std::to_string(steps));
  freezeModule(*ae);
  freezeModule(*mcm);
  std::vector<torch::Tensor> latents = clipLatents(ae, data);
  const auto [mean, std] = latentStatistics(latents);
  generator->setLatentStatistics(mean, std);
  GenTrainContext ctx{generator,         ae, mcm, &text, &data, plans, config, makeGenerator(seed),
                      std::move(latents)};
  auto optimizer = makeAdamW(generator->parameters(), config.train);
  TrainHistory history;
  const auto start = std::chrono::steady_clock::now();
  for (int step = 0; step < steps; ++step) {
    setLearningRate(*optimizer, learningRateAt(config.train, step, steps));
    optimizer->zero_grad();
    history.loss.push_back(genTrainStep(ctx).at("loss"));
    if (config.train.grad_clip > 0)
      torch::nn::utils::clip_grad_norm_(generator->parameters(), config.train.grad_clip);
    optimizer->step();
  }
  history.seconds_per_step =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / steps;
  generator->eval();
  return history;
}

}  // namespace xmogen
