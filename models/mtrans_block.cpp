#include "models/mtrans_block.h"

#include <cmath>
#include <limits>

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
                                 double dropout)
    : heads_(heads) {
  using torch::nn::LayerNorm;
  using torch::nn::LayerNormOptions;
  using torch::nn::Linear;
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
  return {splitHeads(cross_k_(memory)), splitHeads(cross_v_(memory))};
}

torch::Tensor MTransBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& padding,
                                       const torch::Tensor& memory_k, const torch::Tensor& memory_v,
                                       const torch::Tensor& memory_padding) {
  const std::vector<torch::Tensor> qkv = qkv_(norm_self_(x)).chunk(3, -1);
  torch::Tensor attended =
      maskedAttention(splitHeads(qkv[0]), splitHeads(qkv[1]), splitHeads(qkv[2]), padding);
  torch::Tensor y = x + dropout_(self_out_(mergeHeads(attended)));
  attended =
      maskedAttention(splitHeads(cross_q_(norm_cross_(y))), memory_k, memory_v, memory_padding);
  y = y + dropout_(cross_out_(mergeHeads(attended)));
  return y + dropout_(fc2_(torch::gelu(fc1_(norm_ffn_(y)))));
}

}  // namespace xmogen
