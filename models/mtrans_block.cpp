#include "models/mtrans_block.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace xmogen {

torch::Tensor maskedAttention(const torch::Tensor& q, const torch::Tensor& k,
                              const torch::Tensor& v, const torch::Tensor& key_padding) {
  torch::Tensor scores = torch::matmul(q, k.transpose(-2, -1)) / std::sqrt(double(q.size(-1)));
  if (!key_padding.defined()) return torch::matmul(torch::softmax(scores, -1), v);
  const torch::Tensor pad = key_padding.unsqueeze(1).unsqueeze(2);  // (B, 1, 1, Lk)
  // The lowest finite float, not -inf: softmax of an all-padded row is then uniform instead of
  // NaN (0/0), and multiplying by the keep mask turns it into zero. Where one key is real,
  // exp(lowest - max) is exactly 0, so padded keys contribute nothing either way.
  scores = scores.masked_fill(pad, std::numeric_limits<float>::lowest());
  const torch::Tensor weights = torch::softmax(scores, -1).masked_fill(pad, 0.0);
  return torch::matmul(weights, v);
}

MTransBlockImpl::MTransBlockImpl(int64_t width, int64_t heads, int64_t ffn, int64_t memory_width,
                                 double dropout, bool adaln)
    : heads_(heads), width_(width), adaln_(adaln) {
  using torch::nn::LayerNorm;
  using torch::nn::LayerNormOptions;
  using torch::nn::Linear;
  if (adaln) {
    // The same self-attention and FFN as the cross block (so the two differ in the text path
    // only); LayerNorms without affine parameters, as in DiT.
    const auto plain = LayerNormOptions({width}).elementwise_affine(false);
    norm_self_ = register_module("norm_self", LayerNorm(plain));
    norm_ffn_ = register_module("norm_ffn", LayerNorm(plain));
    qkv_ = register_module("qkv", Linear(width, 3 * width));
    self_out_ = register_module("self_out", Linear(width, width));
    fc1_ = register_module("fc1", Linear(width, ffn));
    fc2_ = register_module("fc2", Linear(ffn, width));
    dropout_ = register_module("dropout", torch::nn::Dropout(dropout));
    modulation_ = register_module("modulation", Linear(memory_width, 6 * width));
    torch::NoGradGuard no_grad;
    modulation_->weight.zero_();
    modulation_->bias.zero_();
    return;
  }
  // The order of registration is the order of the initialising random draws: unchanged, so a
  // cross generator of a given seed is bit-identical to the one before the AdaLN variant.
  norm_self_ = register_module("norm_self", LayerNorm(LayerNormOptions({width})));
  norm_cross_ = register_module("norm_cross", LayerNorm(LayerNormOptions({width})));
  norm_ffn_ = register_module("norm_ffn", LayerNorm(LayerNormOptions({width})));
  qkv_ = register_module("qkv", Linear(width, 3 * width));
  self_out_ = register_module("self_out", Linear(width, width));
  cross_q_ = register_module("cross_q", Linear(width, width));
  cross_k_ = register_module("cross_k", Linear(memory_width, width));
  cross_v_ = register_module("cross_v", Linear(memory_width, width));
  cross_out_ = register_module("cross_out", Linear(width, width));
  fc1_ = register_module("fc1", Linear(width, ffn));
  fc2_ = register_module("fc2", Linear(ffn, width));
  dropout_ = register_module("dropout", torch::nn::Dropout(dropout));
}

torch::Tensor MTransBlockImpl::splitHeads(const torch::Tensor& x) const {
  return x.view({x.size(0), x.size(1), heads_, x.size(2) / heads_}).transpose(1, 2);
}

torch::Tensor MTransBlockImpl::mergeHeads(const torch::Tensor& x) const {
  return x.transpose(1, 2).reshape({x.size(0), x.size(2), x.size(1) * x.size(3)});
}

std::pair<torch::Tensor, torch::Tensor> MTransBlockImpl::memoryKeysValues(
    const torch::Tensor& memory) {
  if (adaln_) throw std::logic_error("MTransBlock: an AdaLN block has no cross-attention memory");
  return {splitHeads(cross_k_(memory)), splitHeads(cross_v_(memory))};
}

torch::Tensor MTransBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& padding,
                                       const torch::Tensor& memory_k, const torch::Tensor& memory_v,
                                       const torch::Tensor& memory_padding) {
  if (adaln_) throw std::logic_error("MTransBlock: an AdaLN block takes forwardModulated");
  const std::vector<torch::Tensor> qkv = qkv_(norm_self_(x)).chunk(3, -1);
  torch::Tensor attended =
      maskedAttention(splitHeads(qkv[0]), splitHeads(qkv[1]), splitHeads(qkv[2]), padding);
  torch::Tensor y = x + dropout_(self_out_(mergeHeads(attended)));
  attended =
      maskedAttention(splitHeads(cross_q_(norm_cross_(y))), memory_k, memory_v, memory_padding);
  y = y + dropout_(cross_out_(mergeHeads(attended)));
  return y + dropout_(fc2_(torch::gelu(fc1_(norm_ffn_(y)))));
}

torch::Tensor MTransBlockImpl::modulation(const torch::Tensor& condition) {
  if (!adaln_) throw std::logic_error("MTransBlock: a cross-attention block has no modulation");
  return modulation_(torch::silu(condition)).view({condition.size(0), 6, width_});
}

torch::Tensor MTransBlockImpl::forwardModulated(const torch::Tensor& x,
                                                const torch::Tensor& padding,
                                                const torch::Tensor& modulation) {
  if (!adaln_) throw std::logic_error("MTransBlock: a cross-attention block takes forward");
  // (B, 1, width) each, broadcast over the sequence.
  const std::vector<torch::Tensor> m = modulation.unsqueeze(2).unbind(1);
  const torch::Tensor h = norm_self_(x) * (1 + m[1]) + m[0];
  const std::vector<torch::Tensor> qkv = qkv_(h).chunk(3, -1);
  const torch::Tensor attended =
      maskedAttention(splitHeads(qkv[0]), splitHeads(qkv[1]), splitHeads(qkv[2]), padding);
  const torch::Tensor y = x + m[2] * dropout_(self_out_(mergeHeads(attended)));
  const torch::Tensor f = norm_ffn_(y) * (1 + m[4]) + m[3];
  return y + m[5] * dropout_(fc2_(torch::gelu(fc1_(f))));
}

}  // namespace xmogen
