#include "models/cgae.h"

#include <ATen/CPUGeneratorImpl.h>

#include <cctype>
#include <cmath>
#include <stdexcept>

#include "core/gloss_body_cues.h"

namespace xmogen {

namespace {

// Encoder node channels: normalised log-length, exists flag, deviation from the species prior
// (all 0 at the root, which carries no bone).
constexpr int kEncoderNodeChannels = 3;
// Within-species deviations are a few percent of log-length; dividing by this scale makes them
// O(1) inputs, so the encoder finds "this individual is 6% larger" without first having to learn
// to subtract a species mean that spans two orders of magnitude.
constexpr double kDeviationScale = 0.05;

// c has unit norm, so its 256 entries are ~0.06: scaled to entries of ~1, the condition layers
// learn at the same pace as the others under Adam (whose steps are lr-sized per weight).
const double kConditionScale = std::sqrt(static_cast<double>(kSpeciesConditionDim));

// PyTorch's default Linear initialisation (uniform in +-1/sqrt(fan_in) for weight and bias),
// drawn from a private generator so the model depends on its seed only.
void initLinear(torch::nn::Linear& linear, at::Generator& gen, bool zero = false) {
  torch::NoGradGuard no_grad;
  const double bound = 1.0 / std::sqrt(static_cast<double>(linear->weight.size(1)));
  if (zero) {
    linear->weight.zero_();
    if (linear->bias.defined()) linear->bias.zero_();
    return;
  }
  linear->weight.uniform_(-bound, bound, gen);
  if (linear->bias.defined()) linear->bias.uniform_(-bound, bound, gen);
}

std::string normaliseName(std::string_view name) {
  std::string out;
  for (char ch : name) {
    const unsigned char u = static_cast<unsigned char>(ch);
    if (ch == ' ' || ch == '-' || ch == '_') {
      if (!out.empty() && out.back() != '_') out += '_';
    } else {
      out += static_cast<char>(std::tolower(u));
    }
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

torch::Tensor conditionTensor(const std::vector<float>& c) {
  if (c.size() != static_cast<size_t>(kSpeciesConditionDim))
    throw std::invalid_argument("Cgae: expected a species condition of " +
                                std::to_string(kSpeciesConditionDim) + " floats, got " +
                                std::to_string(c.size()));
  return torch::tensor(c, torch::kFloat32);
}

}  // namespace

CgaeImpl::CgaeImpl(const CgaeConfig& config, uint64_t seed) : config_(config) {
  if (config.hidden < 1 || config.layers < 1 || config.latent < 1)
    throw std::invalid_argument("Cgae: expected hidden, layers and latent >= 1");
  const int h = config.hidden;
  const int id_dim = jointIdentityDim();
  identity_ = register_buffer("identity", jointIdentityFeatures());
  mirror_ = register_buffer("mirror", mirrorBoneIndex());
  log_mean_ = register_buffer("log_mean", torch::zeros({kNumBones}));
  log_std_ = register_buffer("log_std", torch::ones({kNumBones}));

  enc_input_ = register_module("enc_input", torch::nn::Linear(kEncoderNodeChannels + id_dim, h));
  enc_cond_ = register_module("enc_cond", torch::nn::Linear(kSpeciesConditionDim, h));
  enc_layers_ = register_module("enc_layers", torch::nn::ModuleList());
  for (int i = 0; i < config.layers; ++i) enc_layers_->push_back(GraphConv(h, h));
  // Flattened readout rather than pooling: z must know which bone deviates, and pooling over
  // nodes would blur that.
  enc_out_ = register_module("enc_out", torch::nn::Linear(kNumJoints * h, 2 * config.latent));

  dec_identity_ = register_module("dec_identity", torch::nn::Linear(id_dim, h));
  dec_latent_ = register_module("dec_latent", torch::nn::Linear(config.latent, h));
  anchors_ = register_buffer("anchors", torch::zeros({0, kSpeciesConditionDim}));
  anchor_prior_ = register_buffer("anchor_prior", torch::zeros({0, kNumJoints}));
  kernel_tau_ = register_buffer("kernel_tau", torch::zeros({}));
  kernel_shrink_ = register_buffer("kernel_shrink", torch::zeros({}));
  anchor_cue_ = register_buffer("anchor_cue", torch::zeros({0, kNumBodyCues}));
  cue_alpha_ = register_buffer("cue_alpha", torch::zeros({kNumBodyCues}));
  cue_bones_ = bodyCueBoneMask();
  dec_prior_ = register_module("dec_prior", torch::nn::Linear(2, h));
  dec_layers_ = register_module("dec_layers", torch::nn::ModuleList());
  for (int i = 0; i < config.layers; ++i) dec_layers_->push_back(GraphConv(h, h));
  dec_length_ = register_module("dec_length", torch::nn::Linear(h, 1));
  dec_tail_ = register_module("dec_tail", torch::nn::Linear(h, 1));

  at::Generator gen = at::detail::createCPUGenerator(seed);
  // The encoder's condition projection starts at zero: its gradient is an outer product with
  // training conditions, so its weights stay in the span of the seen species' vectors and a new
  // name's component outside that span (its own leaf synset) adds nothing.
  initLinear(enc_input_, gen);
  initLinear(enc_cond_, gen, /*zero=*/true);
  initLinear(enc_out_, gen);
  initLinear(dec_identity_, gen);
  initLinear(dec_latent_, gen);
  initLinear(dec_prior_, gen);
  initLinear(dec_length_, gen, /*zero=*/true);
  initLinear(dec_tail_, gen, /*zero=*/true);
  for (auto* layers : {&enc_layers_, &dec_layers_})
    for (const auto& m : **layers) initLinear(m->as<GraphConvImpl>()->linear_, gen);
}

void CgaeImpl::setBoneStatistics(const torch::Tensor& log_mean, const torch::Tensor& log_std) {
  TORCH_CHECK(log_mean.numel() == kNumBones && log_std.numel() == kNumBones,
              "Cgae::setBoneStatistics: expected 24 means and 24 stds");
  TORCH_CHECK(torch::isfinite(log_mean).all().item<bool>() && (log_std > 0).all().item<bool>(),
              "Cgae::setBoneStatistics: expected finite means and stds > 0");
  torch::NoGradGuard no_grad;
  log_mean_.copy_(log_mean.reshape({kNumBones}));
  log_std_.copy_(log_std.reshape({kNumBones}));
}

void CgaeImpl::setConditionAnchors(const torch::Tensor& anchors, const torch::Tensor& anchor_bones,
                                   double tau, double shrink, const torch::Tensor& anchor_cues,
                                   const BodyCues& cue_alphas) {
  TORCH_CHECK(anchors.dim() == 2 && anchors.size(1) == kSpeciesConditionDim,
              "Cgae::setConditionAnchors: expected anchors (K, 256), got ", anchors.sizes());
  TORCH_CHECK(anchor_bones.dim() == 2 && anchor_bones.size(0) == anchors.size(0) &&
                  anchor_bones.size(1) == kNumBones,
              "Cgae::setConditionAnchors: expected anchor bones (K, 24), got ",
              anchor_bones.sizes());
  TORCH_CHECK(std::isfinite(tau) && tau > 0, "Cgae::setConditionAnchors: expected tau > 0");
  TORCH_CHECK(shrink >= 0 && shrink <= 1, "Cgae::setConditionAnchors: expected shrink in [0, 1]");
  TORCH_CHECK(
      !anchor_cues.defined() || (anchor_cues.dim() == 2 && anchor_cues.size(0) == anchors.size(0) &&
                                 anchor_cues.size(1) == kNumBodyCues),
      "Cgae::setConditionAnchors: expected anchor cues (K, 4), one row per anchor");
  for (double a : cue_alphas)
    TORCH_CHECK(std::isfinite(a) && a >= 0, "Cgae::setConditionAnchors: expected cue alphas >= 0");
  const auto b = anchor_bones.to(torch::kFloat32);
  const auto exists = existingBoneMask(b);
  const auto normalised = exists * (torch::log(b.clamp_min(1e-6)) - log_mean_) / log_std_;
  const auto tail =
      (b.index_select(1, torch::tensor({int64_t{kTail1 - 1}})) > 0).to(torch::kFloat32);
  // set_data keeps the registered tensors' identity, so the module's parameter and buffer lists
  // see the new shapes.
  anchors_.set_data(anchors.to(torch::kFloat32).contiguous().clone());
  anchor_prior_.set_data(torch::cat({tail, normalised}, 1).contiguous());
  kernel_tau_.set_data(torch::full({}, tau, torch::kFloat32));
  kernel_shrink_.set_data(torch::full({}, shrink, torch::kFloat32));
  anchor_cue_.set_data(anchor_cues.defined() ? anchor_cues.to(torch::kFloat32).contiguous().clone()
                                             : torch::zeros({anchors.size(0), kNumBodyCues}));
  auto alphas = torch::zeros({kNumBodyCues});
  if (anchor_cues.defined())
    for (int d = 0; d < kNumBodyCues; ++d) alphas[d] = cue_alphas[d];
  cue_alpha_.set_data(alphas);
}

void CgaeImpl::reserveAnchors(int64_t count) {
  TORCH_CHECK(count >= 0, "Cgae::reserveAnchors: expected count >= 0");
  anchors_.set_data(torch::zeros({count, kSpeciesConditionDim}));
  anchor_prior_.set_data(torch::zeros({count, kNumJoints}));
  anchor_cue_.set_data(torch::zeros({count, kNumBodyCues}));
}

torch::Tensor CgaeImpl::conditionKernel(const torch::Tensor& c) const {
  torch::Tensor seen;
  return conditionKernel(c, &seen);
}

torch::Tensor CgaeImpl::conditionKernel(const torch::Tensor& c, torch::Tensor* seen) const {
  if (anchors_.size(0) == 0) {
    *seen = torch::zeros({c.size(0), 1}, torch::kBool);
    return torch::zeros({c.size(0), 0}, c.options());
  }
  const auto cosine = torch::matmul(c, anchors_.t());
  const auto same = cosine > 1.0 - 1e-5;
  const auto exact = torch::where(same, torch::zeros_like(cosine), torch::full_like(cosine, -1e9));
  const auto exact_row = same.any(1, true);
  *seen = exact_row;
  const auto logits = torch::where(exact_row, exact, kernel_tau_ * cosine);
  const auto soft = torch::softmax(logits, 1);
  // Shrinkage toward the mean anchor applies to new names only: a seen name keeps its own anchor.
  const auto shrunk = (1 - kernel_shrink_) * soft + kernel_shrink_ / anchors_.size(0);
  return torch::where(exact_row, soft, shrunk);
}

torch::Tensor CgaeImpl::speciesPrior(const torch::Tensor& c, const torch::Tensor& cue) const {
  if (anchors_.size(0) == 0) return torch::zeros({c.size(0), kNumJoints}, c.options());
  torch::Tensor seen;
  const auto phi = conditionKernel(c, &seen);
  auto prior = torch::matmul(phi, anchor_prior_);
  if (!cue.defined()) return prior;
  TORCH_CHECK(cue.dim() == 2 && cue.size(1) == kNumBodyCues &&
                  (cue.size(0) == c.size(0) || cue.size(0) == 1),
              "Cgae: expected body cues (B, 4) for ", c.size(0), " conditions, got ", cue.sizes());
  // Log-metre shift of each bone by the cues about it, in each bone's normalised units.
  const auto relatives = torch::matmul(phi, anchor_cue_);
  auto shift = torch::matmul((cue.to(torch::kFloat32) - relatives) * cue_alpha_,
                             cue_bones_.to(cue.device()));
  // A seen name is its own anchor and stays exactly that, even when its cues are read differently
  // from the ones stored with it (a bundle from an older gloss reader).
  shift = shift * (~seen).to(shift.dtype());
  const auto bones = prior.slice(1, 1) + shift / log_std_;
  return torch::cat({prior.slice(1, 0, 1), bones}, 1);
}

torch::Tensor existingBoneMask(const torch::Tensor& bones) {
  return (bones > 0).to(torch::kFloat32);
}

std::pair<torch::Tensor, torch::Tensor> CgaeImpl::encode(const torch::Tensor& bones,
                                                         const torch::Tensor& c,
                                                         const torch::Tensor& cue) {
  TORCH_CHECK(bones.dim() == 2 && bones.size(1) == kNumBones,
              "Cgae::encode: expected bones (B, 24)");
  TORCH_CHECK(c.dim() == 2 && c.size(0) == bones.size(0) && c.size(1) == kSpeciesConditionDim,
              "Cgae::encode: expected c (B, 256) with the bones' batch size");
  const int64_t batch = bones.size(0);
  const auto exists = existingBoneMask(bones);
  // Missing bones get 0 (the mean) plus a 0 flag: log(0) must never reach the network.
  const auto log_b = torch::log(bones.clamp_min(1e-6));
  const auto normalised = exists * (log_b - log_mean_) / log_std_;
  const auto deviation =
      exists * (normalised - speciesPrior(c, cue).slice(1, 1)) * log_std_ / kDeviationScale;
  const auto nodes =
      torch::stack({bonesToNodes(normalised), bonesToNodes(exists), bonesToNodes(deviation)}, 2);
  auto h =
      torch::cat({nodes, identity_.unsqueeze(0).expand({batch, kNumJoints, identity_.size(1)})}, 2);
  h = enc_input_(h) + enc_cond_(c * kConditionScale).unsqueeze(1);
  for (const auto& layer : *enc_layers_) h = layer->as<GraphConvImpl>()->forward(h);
  const auto stats = enc_out_(h.reshape({batch, -1}));
  auto mu = stats.slice(1, 0, config_.latent);
  auto logvar = stats.slice(1, config_.latent).clamp(-12.0, 6.0);
  return {mu, logvar};
}

CgaeDecoded CgaeImpl::decode(const torch::Tensor& z, const torch::Tensor& c,
                             const torch::Tensor& cue) {
  TORCH_CHECK(z.dim() == 2 && z.size(1) == config_.latent, "Cgae::decode: expected z (B, ",
              config_.latent, "), got ", z.sizes());
  TORCH_CHECK(c.dim() == 2 && c.size(0) == z.size(0) && c.size(1) == kSpeciesConditionDim,
              "Cgae::decode: expected c (B, 256) with z's batch size");
  // Every node starts from its identity, the species (c, through the kernel prior; column 0 of
  // the anchors' prior is the tail flag) and the individual (z).
  const int64_t batch = z.size(0);
  auto prior = speciesPrior(c, cue);
  // Per node: [smoothed normalised log-length of its bone, tail share] (root: [0, tail share]).
  const auto tail_share = prior.slice(1, 0, 1);
  prior =
      torch::stack({bonesToNodes(prior.slice(1, 1)), tail_share.expand({batch, kNumJoints})}, 2);
  auto h = dec_identity_(identity_).unsqueeze(0) + dec_prior_(prior) + dec_latent_(z).unsqueeze(1);
  h = torch::silu(h);
  for (const auto& layer : *dec_layers_) h = layer->as<GraphConvImpl>()->forward(h);
  // The network predicts a correction to the kernel prior (zero at initialisation), so an
  // untrained or barely trained model already answers with the relatives' blend.
  const auto normalised = nodesToBones(prior.select(2, 0) + dec_length_(h).squeeze(2));
  auto log_b = log_mean_ + log_std_ * normalised;
  log_b = 0.5 * (log_b + log_b.index_select(1, mirror_));
  // Likewise the tail gate starts at the log-odds of the relatives' tail share.
  const auto share = tail_share.squeeze(1).clamp(1e-3, 1.0 - 1e-3);
  const auto prior_logit =
      anchors_.size(0) ? torch::log(share) - torch::log1p(-share) : torch::zeros_like(share);
  return {log_b, prior_logit + dec_tail_(h.mean(1)).squeeze(1)};
}

CgaeForward CgaeImpl::forward(const torch::Tensor& bones, const torch::Tensor& c,
                              c10::optional<at::Generator> generator, const torch::Tensor& cue) {
  auto [mu, logvar] = encode(bones, c, cue);
  torch::Tensor z = mu;
  if (is_training()) {
    const auto eps = generator ? torch::randn(mu.sizes(), *generator, mu.options())
                               : torch::randn(mu.sizes(), mu.options());
    z = mu + eps * torch::exp(0.5 * logvar);
  }
  return {decode(z, c, cue), mu, logvar};
}

torch::Tensor CgaeImpl::bonesInMetres(const CgaeDecoded& decoded) const {
  const auto tail = tailBoneMask().to(decoded.log_bones.device());
  const auto has_tail = (decoded.tail_logit > 0).to(torch::kFloat32).unsqueeze(1);
  const auto keep = 1.0f - tail + tail * has_tail;
  return torch::exp(decoded.log_bones) * keep;
}

torch::Tensor CgaeImpl::sample(const torch::Tensor& c, const torch::Tensor& z,
                               const torch::Tensor& cue) {
  torch::NoGradGuard no_grad;
  auto c2 = c.dim() == 1 ? c.unsqueeze(0) : c;
  auto z2 = z.dim() == 1 ? z.unsqueeze(0) : z;
  TORCH_CHECK(c2.dim() == 2 && c2.size(1) == kSpeciesConditionDim,
              "Cgae::sample: expected c (256) or (B, 256), got ", c.sizes());
  TORCH_CHECK(z2.dim() == 2 && z2.size(1) == config_.latent, "Cgae::sample: expected z (",
              config_.latent, ") or (B, ", config_.latent, "), got ", z.sizes());
  const int64_t batch = std::max(c2.size(0), z2.size(0));
  TORCH_CHECK((c2.size(0) == 1 || c2.size(0) == batch) && (z2.size(0) == 1 || z2.size(0) == batch),
              "Cgae::sample: c and z batch sizes must match or be 1");
  c2 = c2.to(torch::kFloat32).expand({batch, kSpeciesConditionDim});
  z2 = z2.to(torch::kFloat32).expand({batch, config_.latent});
  torch::Tensor cue2;
  if (cue.defined()) {
    cue2 = cue.dim() == 1 ? cue.unsqueeze(0) : cue;
    TORCH_CHECK(cue2.dim() == 2 && cue2.size(1) == kNumBodyCues &&
                    (cue2.size(0) == 1 || cue2.size(0) == batch),
                "Cgae::sample: expected body cues (4) or (B, 4), got ", cue.sizes());
    cue2 = cue2.to(torch::kFloat32).expand({batch, kNumBodyCues});
  }
  return bonesInMetres(decode(z2, c2, cue2));
}

BoneLengths CgaeImpl::sampleBones(const std::vector<float>& c, const std::vector<float>& z,
                                  std::optional<BodyCues> cues) {
  if (!z.empty() && z.size() != static_cast<size_t>(config_.latent))
    throw std::invalid_argument("Cgae: expected z of " + std::to_string(config_.latent) +
                                " floats (or none for z = 0), got " + std::to_string(z.size()));
  const auto zt = z.empty() ? torch::zeros({config_.latent}) : torch::tensor(z, torch::kFloat32);
  torch::Tensor cue;
  if (cues) {
    cue = torch::empty({kNumBodyCues});
    for (int d = 0; d < kNumBodyCues; ++d) cue[d] = (*cues)[d];
  }
  const auto b = sample(conditionTensor(c), zt, cue).to(torch::kFloat64).contiguous();
  BoneLengths out{};
  for (int i = 0; i < kNumBones; ++i) out[i] = b[0][i].item<double>();
  return out;
}

std::array<Vec3, kNumJoints> CgaeImpl::tpose(const std::vector<float>& c, BodyPlan plan,
                                             const std::vector<float>& z,
                                             std::optional<BodyCues> cues) {
  return restPose(plan, sampleBones(c, z, cues));
}

std::array<Vec3, kNumJoints> CgaeImpl::tpose(std::string_view name, const std::vector<float>& z) {
  const ResolvedSpecies s = resolveSpecies(name);
  return tpose(s.condition, s.plan, z, s.cues);
}

CgaeLossTerms cgaeLoss(const CgaeForward& out, const torch::Tensor& bones,
                       const torch::Tensor& has_tail, double beta, double tail_weight) {
  const auto exists = existingBoneMask(bones);
  const auto target = torch::log(bones.clamp_min(1e-6));
  const auto err = (out.decoded.log_bones - target) * exists;
  CgaeLossTerms t;
  t.recon = err.pow(2).sum(1).mean();
  t.tail =
      torch::binary_cross_entropy_with_logits(out.decoded.tail_logit, has_tail.to(torch::kFloat32));
  t.kl = (-0.5 * (1 + out.logvar - out.mu.pow(2) - out.logvar.exp()).sum(1)).mean();
  t.total = t.recon + tail_weight * t.tail + beta * t.kl;
  return t;
}

ResolvedSpecies resolveSpecies(std::string_view name, const SpeciesTable& table) {
  const std::string key = normaliseName(name);
  for (const Species& s : table.all()) {
    if (key == normaliseName(s.id) || key == normaliseName(s.display_name) ||
        key == normaliseName(s.wordnet_lemma))
      return {std::string(name),
              &s,
              speciesCondition(s.wordnet_lemma),
              speciesBodyCues(s.wordnet_lemma),
              s.plan,
              s.id};
  }
  std::vector<std::string> candidates;
  for (const Species& s : table.all()) {
    candidates.push_back(s.id);
    candidates.push_back(s.display_name);
  }
  ResolvedSpecies r{std::string(name),
                    nullptr,
                    speciesCondition(name, candidates),
                    speciesBodyCues(name, candidates),
                    BodyPlan::kQuadruped,
                    ""};
  double best = -2.0;
  for (const Species& s : table.all()) {
    const double sim = conditionSimilarity(r.condition, speciesCondition(s.wordnet_lemma));
    if (sim > best) {
      best = sim;
      r.plan = s.plan;
      r.plan_source = s.id;
    }
  }
  return r;
}

std::vector<TposeSample> sampleTposes(Cgae& model, std::string_view name, int count, uint64_t seed,
                                      bool include_typical, double temperature,
                                      const SpeciesTable& table) {
  if (count < 1)
    throw std::invalid_argument("tpose: expected --samples >= 1, got " + std::to_string(count));
  if (!(temperature >= 0)) throw std::invalid_argument("tpose: expected a temperature >= 0");
  const ResolvedSpecies s = resolveSpecies(name, table);
  model->eval();
  at::Generator gen = at::detail::createCPUGenerator(seed);
  std::vector<TposeSample> out;
  for (int k = 0; k < count; ++k) {
    TposeSample t;
    t.z.assign(model->latentDim(), 0.0f);
    if (k > 0 || !include_typical) {
      const auto z = (torch::randn({model->latentDim()}, gen) * temperature).contiguous();
      for (int i = 0; i < model->latentDim(); ++i) t.z[i] = z[i].item<float>();
    }
    t.bones = model->sampleBones(s.condition, t.z, s.cues);
    t.joints = restPose(s.plan, t.bones);
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace xmogen
