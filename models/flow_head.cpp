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

}  // namespace xmogen
