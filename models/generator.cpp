#include "models/generator.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace xmogen {

namespace {

std::string shapeOf(const torch::Tensor& t) {
  if (!t.defined()) return "none";
  std::string s = "(";
  for (int64_t i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  return s + ")";
}

[[noreturn]] void refuse(const std::string& what, const std::string& expected,
                         const torch::Tensor& got) {
  throw std::invalid_argument("generator: expected " + what + " " + expected + ", got " +
                              shapeOf(got));
}

// Sinusoidal table (length, width) of "Attention is all you need" (even channels sin, odd cos).
torch::Tensor sinusoidalPositions(int64_t length, int64_t width) {
  const torch::Tensor position = torch::arange(length, torch::kFloat32).unsqueeze(1);
  const torch::Tensor freq =
      torch::exp(torch::arange(0, width, 2, torch::kFloat32) * (-std::log(10000.0) / width));
  torch::Tensor pe = torch::zeros({length, width});
  pe.slice(1, 0, width, 2).copy_(torch::sin(position * freq));
  pe.slice(1, 1, width, 2).copy_(torch::cos(position * freq).slice(1, 0, width / 2));
  return pe;
}

// (B, 25, 3) metres -> (B, 76): pelvis-relative coordinates over height, then log height.
torch::Tensor tposeFeatures(const torch::Tensor& tpose) {
  const torch::Tensor height =
      std::get<0>(tpose.select(2, 1).max(1, /*keepdim=*/true)).clamp_min(1e-3);  // (B, 1)
  const torch::Tensor relative = (tpose - tpose.narrow(1, 0, 1)) / height.unsqueeze(2);
  return torch::cat({relative.flatten(1), torch::log(height)}, 1);
}

torch::Tensor padColumns(const torch::Tensor& t, int64_t length, int64_t dim, bool value) {
  const int64_t missing = length - t.size(dim);
  if (missing == 0) return t;
  std::vector<int64_t> shape = t.sizes().vec();
  shape[dim] = missing;
  return torch::cat({t, torch::full(shape, value ? 1 : 0, t.options())}, dim);
}

}  // namespace

TextMemory TextMemory::concat(const TextMemory& a, const TextMemory& b) {
  if (a.keys.size() != b.keys.size() || a.modulations.size() != b.modulations.size())
    throw std::invalid_argument("TextMemory::concat: memories of different block counts");
  const int64_t length = std::max(a.padding.size(1), b.padding.size(1));
  TextMemory out;
  for (size_t i = 0; i < a.keys.size(); ++i) {
    // Keys/values of padded columns are zeros: they get no attention weight anyway.
    out.keys.push_back(torch::cat(
        {padColumns(a.keys[i], length, 2, false), padColumns(b.keys[i], length, 2, false)}));
    out.values.push_back(torch::cat(
        {padColumns(a.values[i], length, 2, false), padColumns(b.values[i], length, 2, false)}));
  }
  for (size_t i = 0; i < a.modulations.size(); ++i)
    out.modulations.push_back(torch::cat({a.modulations[i], b.modulations[i]}));
  out.padding =
      torch::cat({padColumns(a.padding, length, 1, true), padColumns(b.padding, length, 1, true)});
  return out;
}

TextMemory TextMemory::select(const torch::Tensor& index) const {
  TextMemory out;
  for (const torch::Tensor& k : keys) out.keys.push_back(k.index_select(0, index));
  for (const torch::Tensor& v : values) out.values.push_back(v.index_select(0, index));
  for (const torch::Tensor& m : modulations) out.modulations.push_back(m.index_select(0, index));
  out.padding = padding.index_select(0, index);
  return out;
}

XMoGenGeneratorImpl::XMoGenGeneratorImpl(const ModelConfig& config, int64_t text_width)
    : latent_dim_(config.ae.latent),
      width_(config.mtrans.width),
      text_width_(text_width),
      use_words_(config.mtrans.use_words),
      use_tpose_(config.mtrans.use_tpose),
      adaln_(config.mtrans.text_mode == "adaln") {
  const MTransConfig& m = config.mtrans;
  if (m.text_mode != "cross" && m.text_mode != "adaln")
    throw std::invalid_argument("generator: expected mtrans.text_mode cross or adaln, got '" +
                                m.text_mode + "'");
  if (latent_dim_ <= 0 || width_ <= 0 || m.heads <= 0 || m.layers <= 0 || m.ffn <= 0 ||
      width_ % m.heads != 0 || text_width <= 0 || config.flow.width <= 0 || config.flow.blocks <= 0)
    throw std::invalid_argument(
        "generator: expected positive sizes with mtrans.width divisible by mtrans.heads and a "
        "positive text width, got mtrans.width " +
        std::to_string(width_) + ", heads " + std::to_string(m.heads) + ", text width " +
        std::to_string(text_width));
  if (use_tpose_)
    tpose_in_ = register_module("tpose_in", torch::nn::Linear(3 * kNumJoints + 1, width_));
  token_in_ = register_module("token_in", torch::nn::Linear(latent_dim_, width_));
  // Small random values (MAR/MARDM's 0.02): the [M] token starts near the latents' mean, 0.
  mask_token_ = register_parameter("mask_token", torch::randn({latent_dim_}) * 0.02);
  null_text_ = register_parameter("null_text", torch::randn({1, 1, text_width}) * 0.02);
  // The memory is normalised once before the per-block projections: a TorchScript tower's
  // features need not be layer-normed as our TextEncoder's are.
  memory_norm_ = register_module("memory_norm",
                                 torch::nn::LayerNorm(torch::nn::LayerNormOptions({text_width})));
  // Registered (and initialised) only in AdaLN mode: the cross mode's random draws are unchanged.
  if (adaln_)
    condition_in_ = register_module("condition_in", torch::nn::Linear(text_width, width_));
  blocks_ = register_module("blocks", torch::nn::ModuleList());
  for (int i = 0; i < m.layers; ++i)
    blocks_->push_back(adaln_ ? MTransBlock(width_, m.heads, m.ffn, width_, m.dropout, true)
                              : MTransBlock(width_, m.heads, m.ffn, text_width, m.dropout));
  final_norm_ =
      register_module("final_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({width_})));
  head_ =
      register_module("head", FlowHead(latent_dim_, width_, config.flow.width, config.flow.blocks));
  latent_mean_ = register_buffer("latent_mean", torch::zeros({latent_dim_}));
  latent_std_ = register_buffer("latent_std", torch::ones({latent_dim_}));
}

void XMoGenGeneratorImpl::setLatentStatistics(const torch::Tensor& mean, const torch::Tensor& std) {
  if (!mean.defined() || mean.sizes() != torch::IntArrayRef({latent_dim_}))
    refuse("latent mean of shape", "(" + std::to_string(latent_dim_) + ")", mean);
  if (!std.defined() || std.sizes() != torch::IntArrayRef({latent_dim_}))
    refuse("latent std of shape", "(" + std::to_string(latent_dim_) + ")", std);
  if (!(std > 0).all().item<bool>() || !torch::isfinite(mean).all().item<bool>() ||
      !torch::isfinite(std).all().item<bool>())
    throw std::invalid_argument("generator: latent statistics must be finite with std > 0");
  torch::NoGradGuard no_grad;
  latent_mean_.copy_(mean);
  latent_std_.copy_(std);
}

torch::Tensor XMoGenGeneratorImpl::normalizeLatents(const torch::Tensor& z) const {
  return (z - latent_mean_) / latent_std_;
}

torch::Tensor XMoGenGeneratorImpl::denormalizeLatents(const torch::Tensor& z) const {
  return z * latent_std_ + latent_mean_;
}

TextMemory XMoGenGeneratorImpl::project(const torch::Tensor& memory, const torch::Tensor& padding) {
  const torch::Tensor normed = memory_norm_(memory);
  TextMemory out;
  for (const auto& block : *blocks_) {
    auto [k, v] = block->as<MTransBlock>()->memoryKeysValues(normed);
    out.keys.push_back(k);
    out.values.push_back(v);
  }
  out.padding = padding;
  return out;
}

TextMemory XMoGenGeneratorImpl::modulate(const torch::Tensor& condition) {
  const torch::Tensor c = condition_in_(memory_norm_(condition));
  TextMemory out;
  for (const auto& block : *blocks_)
    out.modulations.push_back(block->as<MTransBlock>()->modulation(c));
  out.padding = torch::zeros({condition.size(0), 1}, torch::kBool);
  return out;
}

TextMemory XMoGenGeneratorImpl::encodeText(const TextFeatures& text, const torch::Tensor& drop) {
  const torch::Tensor& s = text.sentence;
  if (!s.defined() || s.dim() != 2 || s.size(1) != text_width_)
    refuse("a sentence feature of shape", "(B, " + std::to_string(text_width_) + ")", s);
  const int64_t batch = s.size(0);
  if (drop.defined() &&
      (drop.scalar_type() != torch::kBool || drop.sizes() != torch::IntArrayRef({batch})))
    refuse("a bool drop mask of shape", "(" + std::to_string(batch) + ")", drop);
  if (adaln_) {
    // s alone (W is not read); a dropped row's condition is the null token, as in nullText().
    const torch::Tensor null = null_text_.view({1, text_width_});
    return modulate(drop.defined() ? torch::where(drop.view({batch, 1}), null, s) : s);
  }
  torch::Tensor memory = s.unsqueeze(1);
  torch::Tensor padding = torch::zeros({batch, 1}, torch::kBool);
  if (use_words_) {
    const torch::Tensor& w = text.words;
    if (!w.defined() || w.dim() != 3 || w.size(0) != batch || w.size(2) != text_width_)
      refuse("word features of shape",
             "(" + std::to_string(batch) + ", L, " + std::to_string(text_width_) + ")", w);
    if (!text.padding.defined() || text.padding.scalar_type() != torch::kBool ||
        text.padding.sizes() != torch::IntArrayRef({batch, w.size(1)}))
      refuse("a bool word padding mask of shape",
             "(" + std::to_string(batch) + ", " + std::to_string(w.size(1)) + ")", text.padding);
    // s is the first memory position and never padded, so no row is without a key.
    memory = torch::cat({memory, w}, 1);
    padding = torch::cat({padding, text.padding}, 1);
  }
  if (drop.defined()) {
    // A dropped row is the null token followed by padding: the same attention output as
    // nullText() (one real key), whatever its length.
    const int64_t length = memory.size(1);
    memory = torch::where(drop.view({batch, 1, 1}), null_text_.expand({batch, length, text_width_}),
                          memory);
    const torch::Tensor after_first = torch::arange(length).view({1, length}) > 0;
    padding = torch::where(drop.view({batch, 1}), after_first.expand({batch, length}), padding);
  }
  return project(memory, padding);
}

TextMemory XMoGenGeneratorImpl::nullText(int64_t batch) {
  if (batch < 1) throw std::invalid_argument("generator: nullText needs batch >= 1");
  if (adaln_) return modulate(null_text_.view({1, text_width_}).expand({batch, text_width_}));
  return project(null_text_.expand({batch, 1, text_width_}),
                 torch::zeros({batch, 1}, torch::kBool));
}

torch::Tensor XMoGenGeneratorImpl::hidden(const torch::Tensor& tokens, const torch::Tensor& masked,
                                          const torch::Tensor& tpose, const TextMemory& memory,
                                          const torch::Tensor& valid) {
  const std::string d = std::to_string(latent_dim_);
  if (!tokens.defined() || tokens.dim() != 3 || tokens.size(2) != latent_dim_)
    refuse("tokens of shape", "(B, L, " + d + ")", tokens);
  const int64_t batch = tokens.size(0), length = tokens.size(1);
  const std::string bl = "(" + std::to_string(batch) + ", " + std::to_string(length) + ")";
  if (!masked.defined() || masked.scalar_type() != torch::kBool ||
      masked.sizes() != torch::IntArrayRef({batch, length}))
    refuse("a bool mask of shape", bl, masked);
  if (valid.defined() &&
      (valid.scalar_type() != torch::kBool || valid.sizes() != torch::IntArrayRef({batch, length})))
    refuse("a bool valid mask of shape", bl, valid);
  const size_t memory_blocks = adaln_ ? memory.modulations.size() : memory.keys.size();
  if (memory.batch() != batch || memory_blocks != blocks_->size())
    throw std::invalid_argument("generator: expected a text memory of " + std::to_string(batch) +
                                " rows and " + std::to_string(blocks_->size()) + " " +
                                (adaln_ ? "AdaLN" : "cross-attention") + " blocks, got " +
                                std::to_string(memory.batch()) + " rows and " +
                                std::to_string(memory_blocks) + " blocks");
  if (use_tpose_ &&
      (!tpose.defined() || tpose.sizes() != torch::IntArrayRef({batch, kNumJoints, 3})))
    refuse("a T-pose of shape", "(" + std::to_string(batch) + ", 25, 3)", tpose);

  const torch::Tensor positions = sinusoidalPositions(length + 1, width_);
  const torch::Tensor input = torch::where(masked.unsqueeze(-1), mask_token_, tokens);
  torch::Tensor x = token_in_(input) + positions.slice(0, 1);
  torch::Tensor padding = valid.defined() ? valid.logical_not() : torch::Tensor();
  int64_t offset = 0;
  if (use_tpose_) {
    const torch::Tensor p = tpose_in_(tposeFeatures(tpose)) + positions[0];
    x = torch::cat({p.unsqueeze(1), x}, 1);
    if (padding.defined())
      padding = torch::cat({torch::zeros({batch, 1}, torch::kBool), padding}, 1);
    offset = 1;
  }
  for (size_t i = 0; i < blocks_->size(); ++i) {
    MTransBlockImpl& block = *blocks_[i]->as<MTransBlock>();
    x = adaln_ ? block.forwardModulated(x, padding, memory.modulations[i])
               : block.forward(x, padding, memory.keys[i], memory.values[i], memory.padding);
  }
  return final_norm_(x).slice(1, offset);
}

torch::Tensor XMoGenGeneratorImpl::velocity(const torch::Tensor& z_tau, const torch::Tensor& tau,
                                            const torch::Tensor& h) {
  if (!z_tau.defined() || z_tau.dim() != 2 || z_tau.size(1) != latent_dim_)
    refuse("z_tau of shape", "(N, " + std::to_string(latent_dim_) + ")", z_tau);
  const int64_t n = z_tau.size(0);
  if (!tau.defined() || tau.sizes() != torch::IntArrayRef({n}))
    refuse("tau of shape", "(" + std::to_string(n) + ")", tau);
  if (!h.defined() || h.sizes() != torch::IntArrayRef({n, width_}))
    refuse("h of shape", "(" + std::to_string(n) + ", " + std::to_string(width_) + ")", h);
  return head_->forward(z_tau, tau, h);
}

FlowHeadInference XMoGenGeneratorImpl::headInference() const { return head_->inference(); }

torch::Tensor tposeTensor(const torch::Tensor& bones, const std::vector<BodyPlan>& plans) {
  if (!bones.defined() || bones.dim() != 2 || bones.size(1) != kNumBones ||
      bones.size(0) != static_cast<int64_t>(plans.size()))
    throw std::invalid_argument("tposeTensor: expected bones of shape (" +
                                std::to_string(plans.size()) + ", 24), got " + shapeOf(bones));
  const torch::Tensor b = bones.to(torch::kFloat64).contiguous();
  const auto ba = b.accessor<double, 2>();
  std::vector<BoneLengths> rows(plans.size());
  for (int64_t i = 0; i < bones.size(0); ++i)
    for (int j = 0; j < kNumBones; ++j) rows[i][j] = ba[i][j];
  return tposeTensor(rows, plans);
}

torch::Tensor tposeTensor(const std::vector<BoneLengths>& bones,
                          const std::vector<BodyPlan>& plans) {
  if (bones.size() != plans.size())
    throw std::invalid_argument("tposeTensor: " + std::to_string(bones.size()) + " bone rows for " +
                                std::to_string(plans.size()) + " plans");
  torch::Tensor out = torch::empty({static_cast<int64_t>(bones.size()), kNumJoints, 3});
  auto oa = out.accessor<float, 3>();
  for (size_t i = 0; i < bones.size(); ++i) {
    const auto pose = restPose(plans[i], bones[i]);
    for (int j = 0; j < kNumJoints; ++j) {
      oa[i][j][0] = static_cast<float>(pose[j].x);
      oa[i][j][1] = static_cast<float>(pose[j].y);
      oa[i][j][2] = static_cast<float>(pose[j].z);
    }
  }
  return out;
}

}  // namespace xmogen
