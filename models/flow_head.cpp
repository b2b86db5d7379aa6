#include "models/flow_head.h"

#include <cmath>

namespace xmogen {

namespace {

constexpr int64_t kTimeFrequencies = 256;  // MAR's frequency_embedding_size

torch::nn::LayerNorm plainNorm(int64_t width) {
  return torch::nn::LayerNorm(
      torch::nn::LayerNormOptions({width}).elementwise_affine(false).eps(1e-6));
}

torch::nn::Linear zeroLinear(int64_t in, int64_t out) {
  torch::nn::Linear layer(in, out);
  torch::NoGradGuard no_grad;
  layer->weight.zero_();
  layer->bias.zero_();
  return layer;
}

}  // namespace

torch::Tensor timestepEmbedding(const torch::Tensor& tau, int64_t width) {
  const int64_t half = width / 2;
  const torch::Tensor freqs =
      torch::exp(-std::log(10000.0) * torch::arange(half, tau.options()) / half);
  const torch::Tensor args = (tau * 1000.0).unsqueeze(-1) * freqs;
  return torch::cat({torch::cos(args), torch::sin(args)}, -1);
}

AdaLnBlockImpl::AdaLnBlockImpl(int64_t width) {
  norm_ = register_module("norm", plainNorm(width));
  modulation_ = register_module("modulation", zeroLinear(width, 3 * width));
  fc1_ = register_module("fc1", torch::nn::Linear(width, width));
  fc2_ = register_module("fc2", torch::nn::Linear(width, width));
}

torch::Tensor AdaLnBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& silu_c) {
  const std::vector<torch::Tensor> m = modulation_(silu_c).chunk(3, -1);  // shift, scale, gate
  const torch::Tensor h = norm_(x) * (1 + m[1]) + m[0];
  return x + m[2] * fc2_(torch::silu(fc1_(h)));
}

FlowHeadImpl::FlowHeadImpl(int64_t latent, int64_t condition, int64_t width, int64_t blocks) {
  input_ = register_module("input", torch::nn::Linear(latent, width));
  condition_ = register_module("condition", torch::nn::Linear(condition, width));
  time_fc1_ = register_module("time_fc1", torch::nn::Linear(kTimeFrequencies, width));
  time_fc2_ = register_module("time_fc2", torch::nn::Linear(width, width));
  blocks_ = register_module("blocks", torch::nn::ModuleList());
  for (int64_t i = 0; i < blocks; ++i) blocks_->push_back(AdaLnBlock(width));
  final_norm_ = register_module("final_norm", plainNorm(width));
  final_modulation_ = register_module("final_modulation", zeroLinear(width, 2 * width));
  output_ = register_module("output", zeroLinear(width, latent));
}

torch::Tensor FlowHeadImpl::forward(const torch::Tensor& z_tau, const torch::Tensor& tau,
                                    const torch::Tensor& h) {
  const torch::Tensor t =
      time_fc2_(torch::silu(time_fc1_(timestepEmbedding(tau, kTimeFrequencies))));
  const torch::Tensor silu_c = torch::silu(condition_(h) + t);
  torch::Tensor x = input_(z_tau);
  for (const auto& block : *blocks_) x = block->as<AdaLnBlock>()->forward(x, silu_c);
  const std::vector<torch::Tensor> m = final_modulation_(silu_c).chunk(2, -1);  // shift, scale
  return output_(final_norm_(x) * (1 + m[1]) + m[0]);
}

FlowHeadInference FlowHeadImpl::inference() const {
  torch::NoGradGuard no_grad;
  FlowHeadInference f;
  f.width_ = input_->weight.size(0);
  f.blocks_ = static_cast<int64_t>(blocks_->size());
  f.input_w_ = input_->weight;
  f.input_b_ = input_->bias;
  f.condition_w_ = condition_->weight;
  f.condition_b_ = condition_->bias;
  f.time1_w_ = time_fc1_->weight;
  f.time1_b_ = time_fc1_->bias;
  f.time2_w_ = time_fc2_->weight;
  f.time2_b_ = time_fc2_->bias;
  std::vector<torch::Tensor> weights, biases;
  for (const auto& module : *blocks_) {
    const AdaLnBlockImpl& block = *module->as<AdaLnBlock>();
    weights.push_back(block.modulation_->weight);
    biases.push_back(block.modulation_->bias);
    f.fc1_w_.push_back(block.fc1_->weight);
    f.fc1_b_.push_back(block.fc1_->bias);
    f.fc2_w_.push_back(block.fc2_->weight);
    f.fc2_b_.push_back(block.fc2_->bias);
  }
  weights.push_back(final_modulation_->weight);
  biases.push_back(final_modulation_->bias);
  f.modulation_w_ = torch::cat(weights);
  f.modulation_b_ = torch::cat(biases);
  // Fold the "1 +" of every scale into its bias: the modulated norm is then one addcmul.
  const int64_t w = f.width_;
  for (int64_t i = 0; i <= f.blocks_; ++i) {
    f.modulation_b_.narrow(0, (3 * i + 1) * w, w).add_(1.0);
  }
  f.output_w_ = output_->weight;
  f.output_b_ = output_->bias;
  return f;
}

torch::Tensor FlowHeadInference::context(const torch::Tensor& h) const {
  return torch::addmm(condition_b_, h, condition_w_.t());
}

torch::Tensor FlowHeadInference::velocity(const torch::Tensor& z_tau, double tau,
                                          const torch::Tensor& context, int64_t copies) const {
  const int64_t w = width_;
  const torch::Tensor t = torch::silu(torch::addmm(
      time1_b_, timestepEmbedding(torch::full({1}, tau, z_tau.options()), kTimeFrequencies),
      time1_w_.t()));
  const torch::Tensor time = torch::addmm(time2_b_, t, time2_w_.t());  // (1, w)
  const torch::Tensor silu_c = torch::silu(context + time);
  const torch::Tensor m = torch::addmm(modulation_b_, silu_c, modulation_w_.t());
  torch::Tensor x = torch::addmm(input_b_, z_tau, input_w_.t());
  if (copies > 1) x = x.repeat({copies, 1});
  const auto part = [&](int64_t i) { return m.narrow(1, i * w, w); };
  for (int64_t b = 0; b < blocks_; ++b) {
    const torch::Tensor y =
        torch::addcmul(part(3 * b), torch::layer_norm(x, {w}, {}, {}, 1e-6), part(3 * b + 1));
    torch::Tensor u = torch::addmm(fc1_b_[b], y, fc1_w_[b].t());
    u = torch::addmm(fc2_b_[b], torch::silu_(u), fc2_w_[b].t());
    x = torch::addcmul(x, part(3 * b + 2), u);
  }
  const int64_t f = 3 * blocks_;
  const torch::Tensor y =
      torch::addcmul(part(f), torch::layer_norm(x, {w}, {}, {}, 1e-6), part(f + 1));
  return torch::addmm(output_b_, y, output_w_.t());
}

}  // namespace xmogen
