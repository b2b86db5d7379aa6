#include "models/text_pretrain.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>

#include "core/motion_features.h"

namespace xmogen {

namespace {

// Both stride-2 stages halve the length; padding batches to a multiple of 4 keeps every clip's
// valid rows aligned with whole output rows.
constexpr int64_t kTimeMultiple = 4;

struct MotionBatch {
  torch::Tensor x;        // (B, T, 76)
  torch::Tensor lengths;  // (B) int64
};

MotionBatch collate(const std::vector<torch::Tensor>& clips) {
  int64_t longest = 1;
  for (const torch::Tensor& c : clips) longest = std::max(longest, c.size(0));
  const int64_t t = (longest + kTimeMultiple - 1) / kTimeMultiple * kTimeMultiple;
  MotionBatch b;
  b.x = torch::zeros({static_cast<int64_t>(clips.size()), t, kFeatureDim});
  b.lengths = torch::empty({static_cast<int64_t>(clips.size())}, torch::kInt64);
  for (size_t i = 0; i < clips.size(); ++i) {
    b.x[static_cast<int64_t>(i)].slice(0, 0, clips[i].size(0)).copy_(clips[i]);
    b.lengths[static_cast<int64_t>(i)] = clips[i].size(0);
  }
  return b;
}

// Rows [start, start + kMaxPretrainRows) of a long clip; the whole clip otherwise.
torch::Tensor crop(const torch::Tensor& f, std::mt19937_64* rng) {
  const int64_t rows = f.size(0);
  if (rows <= kMaxPretrainRows) return f;
  int64_t start = 0;
  if (rng) start = std::uniform_int_distribution<int64_t>(0, rows - kMaxPretrainRows)(*rng);
  return f.slice(0, start, start + kMaxPretrainRows);
}

torch::Tensor featuresTensor(const MotionFeatures& f) {
  return torch::from_blob(const_cast<float*>(f.values.data()), {f.rows, kFeatureDim},
                          torch::kFloat32)
      .clone();
}

}  // namespace

ClipMotionEncoderImpl::ClipMotionEncoderImpl(int64_t channels, int64_t width) {
  namespace nn = torch::nn;
  input_ =
      register_module("input", nn::Conv1d(nn::Conv1dOptions(kFeatureDim, channels, 3).padding(1)));
  stages_ = register_module("stages", nn::ModuleList());
  for (int i = 0; i < 2; ++i) {
    // Down-sample by 2, then one dilated residual convolution (wider receptive field per stage).
    stages_->push_back(nn::Conv1d(nn::Conv1dOptions(channels, channels, 4).stride(2).padding(1)));
    stages_->push_back(nn::Conv1d(nn::Conv1dOptions(channels, channels, 3).padding(2).dilation(2)));
  }
  pool_norm_ = register_module("pool_norm", nn::LayerNorm(nn::LayerNormOptions({2 * channels})));
  output_ = register_module("output", nn::Linear(2 * channels, width));
}

torch::Tensor ClipMotionEncoderImpl::forward(const torch::Tensor& x, const torch::Tensor& lengths) {
  if (x.dim() != 3 || x.size(2) != kFeatureDim || x.size(1) % kTimeMultiple != 0)
    throw std::invalid_argument(
        "motion encoder: expected features (B, T, 76) with T a multiple "
        "of 4");
  torch::Tensor h = torch::gelu(input_(x.transpose(1, 2)));  // (B, C, T)
  for (size_t i = 0; i < stages_->size(); i += 2) {
    h = torch::gelu((*stages_)[i]->as<torch::nn::Conv1d>()->forward(h));
    h = h + torch::gelu((*stages_)[i + 1]->as<torch::nn::Conv1d>()->forward(h));
  }
  // Mean over the rows that came from real frames (ceil(length / 4) after two halvings).
  const torch::Tensor valid_rows = (lengths + kTimeMultiple - 1).div(kTimeMultiple, "floor");
  const torch::Tensor mask =
      (torch::arange(h.size(2), torch::kInt64).unsqueeze(0) < valid_rows.unsqueeze(1))
          .to(torch::kFloat32);  // (B, T/4)
  const torch::Tensor m = mask.unsqueeze(1);
  const torch::Tensor mean = (h * m).sum(2) / mask.sum(1, /*keepdim=*/true).clamp_min(1.0);
  const torch::Tensor peak = h.masked_fill(m == 0, -1e4).amax(2);
  return output_(pool_norm_(torch::cat({mean, peak}, 1)));
}

TextMotionModelImpl::TextMotionModelImpl(const TextEncoderConfig& config, int64_t vocab_size) {
  text_ = register_module("text", TextEncoder(config, vocab_size));
  text_projection_ =
      register_module("text_projection", torch::nn::Linear(config.width, config.width));
  motion_ = register_module("motion", ClipMotionEncoder(2 * config.width, config.width));
  log_scale_ = register_parameter("log_scale", torch::full({1}, std::log(1.0 / 0.07)));
}

torch::Tensor TextMotionModelImpl::embedText(const torch::Tensor& ids,
                                             const torch::Tensor& padding) {
  return torch::nn::functional::normalize(text_projection_(text_->forward(ids, padding).sentence),
                                          torch::nn::functional::NormalizeFuncOptions().dim(1));
}

torch::Tensor TextMotionModelImpl::embedMotion(const torch::Tensor& x,
                                               const torch::Tensor& lengths) {
  return torch::nn::functional::normalize(motion_->forward(x, lengths),
                                          torch::nn::functional::NormalizeFuncOptions().dim(1));
}

torch::Tensor TextMotionModelImpl::loss(const torch::Tensor& text_embedding,
                                        const torch::Tensor& motion_embedding) {
  // CLIP caps the scale at 100 so the logits cannot grow without bound on an easy batch.
  const torch::Tensor scale = log_scale_.clamp_max(std::log(100.0)).exp();
  const torch::Tensor logits = scale * text_embedding.matmul(motion_embedding.t());
  const torch::Tensor labels = torch::arange(logits.size(0), torch::kInt64);
  return 0.5 * (torch::nn::functional::cross_entropy(logits, labels) +
                torch::nn::functional::cross_entropy(logits.t(), labels));
}

MotionTextSet loadMotionTextSet(const Dataset& dataset, const std::string& split,
                                const FeatureStats& stats) {
  MotionTextSet set;
  for (const std::string& id : dataset.split(split)) {
    std::vector<Caption> captions = dataset.readCaptions(id);
    if (captions.empty()) continue;
    const MotionClip clip = dataset.readClip(id);
    if (clip.frames < 2) continue;
    MotionFeatures f = encodeFeatures(clip);
    stats.normalize(f);
    set.ids.push_back(id);
    set.features.push_back(featuresTensor(f));
    std::vector<std::string> texts;
    // Every zoo caption describes the whole clip; HumanML3D has captions of time spans too, which
    // still describe part of this clip, so they are kept as (noisier) positives.
    for (const Caption& c : captions) texts.push_back(c.text);
    set.captions.push_back(std::move(texts));
  }
  if (set.ids.empty())
    throw std::runtime_error(dataset.dir().string() + ": split '" + split +
                             "' has no clip with captions and at least two frames");
  return set;
}

TextPretrainData prepareTextPretrain(const Dataset& dataset, const ModelConfig& config) {
  TextPretrainData data{
      Tokenizer(buildVocabulary(dataset, config.text.min_word_count), config.text.max_words),
      loadMotionTextSet(dataset, "train", dataset.readStats()),
      {}};
  const int64_t clips = static_cast<int64_t>(data.set.ids.size());
  if (clips < 2)
    throw std::runtime_error(
        "text pre-training: the train split needs at least two clips "
        "(a contrastive batch needs negatives), got " +
        std::to_string(clips));
  // Tokenise every caption once; training then only gathers ids.
  data.tokens.resize(data.set.ids.size());
  for (size_t i = 0; i < data.set.ids.size(); ++i)
    for (const std::string& c : data.set.captions[i])
      data.tokens[i].push_back(data.tokenizer.encode(c));
  return data;
}

torch::Tensor textPretrainLoss(TextMotionModel& model, const TextPretrainData& data, int64_t batch,
                               std::mt19937_64& rng, std::vector<int64_t>& order) {
  const int64_t clips = static_cast<int64_t>(data.set.ids.size());
  if (batch < 2 || batch > clips || static_cast<int64_t>(order.size()) != clips)
    throw std::invalid_argument(
        "text pre-training: expected 2 <= batch <= clips and one order "
        "entry per clip");
  // B distinct clips (a partial Fisher-Yates shuffle), one random caption each.
  std::vector<torch::Tensor> motions;
  std::vector<std::vector<int64_t>> ids;
  for (int64_t b = 0; b < batch; ++b) {
    const int64_t j = std::uniform_int_distribution<int64_t>(b, clips - 1)(rng);
    std::swap(order[b], order[j]);
    const size_t clip = static_cast<size_t>(order[b]);
    motions.push_back(crop(data.set.features[clip], &rng));
    const auto& choices = data.tokens[clip];
    ids.push_back(choices[std::uniform_int_distribution<size_t>(0, choices.size() - 1)(rng)]);
  }
  int64_t length = 1;
  for (const auto& row : ids) length = std::max<int64_t>(length, row.size());
  torch::Tensor id_tensor = torch::full({batch, length}, Vocabulary::kPad, torch::kInt64);
  torch::Tensor padding = torch::ones({batch, length}, torch::kBool);
  auto id_access = id_tensor.accessor<int64_t, 2>();
  auto pad_access = padding.accessor<bool, 2>();
  for (int64_t b = 0; b < batch; ++b)
    for (size_t i = 0; i < ids[b].size(); ++i) {
      id_access[b][static_cast<int64_t>(i)] = ids[b][i];
      pad_access[b][static_cast<int64_t>(i)] = false;
    }
  const MotionBatch mb = collate(motions);
  model->train();
  return model->loss(model->embedText(id_tensor, padding), model->embedMotion(mb.x, mb.lengths));
}

TextPretrainResult pretrainTextEncoder(const Dataset& dataset, const ModelConfig& config, int steps,
                                       uint64_t seed, const TextPretrainOptions& options) {
  if (steps < 1)
    throw std::invalid_argument("text pre-training: expected steps >= 1, got " +
                                std::to_string(steps));
  torch::manual_seed(seed);
  std::mt19937_64 rng(seed);

  const TextPretrainData data = prepareTextPretrain(dataset, config);
  TextPretrainResult result{data.tokenizer, nullptr, {}, 0.0};
  const int64_t clips = static_cast<int64_t>(data.set.ids.size());

  result.model = TextMotionModel(config.text, result.tokenizer.vocabulary().size());
  TextMotionModel& model = result.model;
  model->train();

  // Weight decay on matrices only, as in CLIP: decaying gains, biases or the temperature pulls
  // them towards 0, which is not a prior anyone wants.
  std::vector<torch::Tensor> decay, no_decay;
  for (const auto& p : model->named_parameters())
    (p.value().dim() >= 2 ? decay : no_decay).push_back(p.value());
  const double base_lr = options.lr > 0 ? options.lr : config.train.lr;
  std::vector<torch::optim::OptimizerParamGroup> groups;
  groups.emplace_back(
      decay, std::make_unique<torch::optim::AdamWOptions>(
                 torch::optim::AdamWOptions(base_lr).weight_decay(config.train.weight_decay)));
  groups.emplace_back(no_decay, std::make_unique<torch::optim::AdamWOptions>(
                                    torch::optim::AdamWOptions(base_lr).weight_decay(0.0)));
  torch::optim::AdamW optimizer(std::move(groups));

  const int64_t batch =
      std::min<int64_t>(options.batch > 0 ? options.batch : config.train.batch, clips);
  const int warmup = options.warmup_steps >= 0 ? options.warmup_steps : config.train.warmup_steps;
  std::vector<int64_t> order(data.set.ids.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int64_t>(i);

  const auto start = std::chrono::steady_clock::now();
  for (int step = 1; step <= steps; ++step) {
    // Linear warm-up, then cosine decay to a tenth: the usual transformer schedule.
    double factor = 1.0;
    if (step <= warmup) {
      factor = static_cast<double>(step) / (warmup + 1);
    } else {
      const double t = static_cast<double>(step - warmup) / std::max(1, steps - warmup);
      factor = 0.1 + 0.9 * 0.5 * (1.0 + std::cos(M_PI * t));
    }
    for (auto& group : optimizer.param_groups())
      static_cast<torch::optim::AdamWOptions&>(group.options()).lr(base_lr * factor);

    optimizer.zero_grad();
    torch::Tensor loss = textPretrainLoss(model, data, batch, rng, order);
    loss.backward();
    if (config.train.grad_clip > 0)
      torch::nn::utils::clip_grad_norm_(model->parameters(), config.train.grad_clip);
    optimizer.step();
    const double value = loss.item<double>();
    result.losses.push_back(value);
    if (options.on_step && !options.on_step(step, value)) break;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.seconds_per_step = seconds / static_cast<double>(result.losses.size());
  freezeModule(*model);
  return result;
}

RetrievalScore textToMotionRetrieval(TextMotionModel model, const Tokenizer& tokenizer,
                                     const MotionTextSet& set, int batch_size, int k,
                                     uint64_t seed) {
  if (batch_size < 2 || k < 1)
    throw std::invalid_argument("retrieval: expected batch_size >= 2 and k >= 1");
  const int64_t n = static_cast<int64_t>(set.ids.size());
  std::vector<int64_t> order(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) order[static_cast<size_t>(i)] = i;
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  const int64_t size = std::min<int64_t>(batch_size, n);

  torch::NoGradGuard no_grad;
  const bool was_training = model->is_training();
  model->eval();
  RetrievalScore score;
  score.batch_size = static_cast<int>(size);
  score.chance = std::min(1.0, static_cast<double>(k) / static_cast<double>(size));
  int hits = 0;
  for (int64_t begin = 0; begin + size <= n; begin += size) {
    std::vector<std::string> captions;
    std::vector<torch::Tensor> motions;
    for (int64_t i = begin; i < begin + size; ++i) {
      const size_t clip = static_cast<size_t>(order[static_cast<size_t>(i)]);
      captions.push_back(set.captions[clip].front());
      motions.push_back(crop(set.features[clip], nullptr));
    }
    const TokenizedBatch text = tokenizer.encodeBatch(captions);
    const MotionBatch mb = collate(motions);
    const torch::Tensor sim =
        model->embedText(text.ids, text.padding).matmul(model->embedMotion(mb.x, mb.lengths).t());
    // Rank of the true clip = how many clips score strictly higher than it.
    const torch::Tensor own = sim.diagonal().unsqueeze(1);
    const torch::Tensor better = (sim > own).sum(1);
    hits += (better < k).sum().item<int>();
    score.queries += static_cast<int>(size);
  }
  if (was_training) model->train();
  score.top_k_accuracy = score.queries ? static_cast<double>(hits) / score.queries : 0.0;
  return score;
}

TransformerTextTower textTowerOf(const TextPretrainResult& result) {
  return TransformerTextTower(result.tokenizer, result.model->text_);
}

}  // namespace xmogen
