// One M-Trans block (DESIGN §4 "M-Trans"), pre-norm: x + SelfAttn(LN(x)) with a key padding
// mask, x + CrossAttn(LN(x), text memory) with the text padding mask, x + FFN(LN(x)) (GELU);
// dropout on every residual branch.
//
// AdaLN variant (mtrans.text_mode "adaln", the MARDM-like baseline of issue 5): no
// cross-attention; a per-block Linear of the text condition c (after SiLU) gives shift, scale and
// gate of the self-attention and FFN branches, DiT's adaLN-Zero:
//   x + gate1 * SelfAttn(LN(x) * (1 + scale1) + shift1), then the same for the FFN with the
// second three. The Linear starts at zero, so every block starts as the identity and the LayerNorms
// have no affine parameters of their own (the modulation is their scale and shift).
//
// Attention is written out (matmul + masked softmax): Debian's LibTorch 1.13 has no
// scaled_dot_product_attention, and the cross-attention keys/values must come from outside
// (computed once per text by memoryKeysValues, reused by every Sampler iteration), which
// torch::nn::MultiheadAttention cannot take.
#pragma once

#include <torch/torch.h>

#include <utility>

namespace xmogen {

// q (B, H, Lq, hd), k and v (B, H, Lk, hd); key_padding (B, Lk) bool, true = not attended, or
// undefined. Padded keys get exactly zero weight (exp underflows), so they never change the
// output; a query whose keys are all padded gets a zero output instead of NaN.
torch::Tensor maskedAttention(const torch::Tensor& q, const torch::Tensor& k,
                              const torch::Tensor& v, const torch::Tensor& key_padding);

class MTransBlockImpl : public torch::nn::Module {
 public:
  // adaln false: cross-attention to a memory of memory_width; true: AdaLN from a condition of
  // memory_width (no cross-attention modules at all).
  MTransBlockImpl(int64_t width, int64_t heads, int64_t ffn, int64_t memory_width, double dropout,
                  bool adaln = false);

  // Cross-attention keys and values of a memory (B, Lw, memory_width): (B, H, Lw, hd) each.
  std::pair<torch::Tensor, torch::Tensor> memoryKeysValues(const torch::Tensor& memory);

  // x (B, S, width); padding (B, S) bool or undefined; memory_k/v from memoryKeysValues with
  // memory_padding (B, Lw) bool. Returns (B, S, width).
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& padding,
                        const torch::Tensor& memory_k, const torch::Tensor& memory_v,
                        const torch::Tensor& memory_padding);

  // AdaLN only. The modulation of a condition (B, memory_width): (B, 6, width), rows shift1,
  // scale1, gate1, shift2, scale2, gate2; computed once per text and reused.
  torch::Tensor modulation(const torch::Tensor& condition);
  // x (B, S, width), padding as in forward, modulation from modulation(). Returns (B, S, width).
  torch::Tensor forwardModulated(const torch::Tensor& x, const torch::Tensor& padding,
                                 const torch::Tensor& modulation);

 private:
  // (B, S, width) -> (B, H, S, hd) and back.
  torch::Tensor splitHeads(const torch::Tensor& x) const;
  torch::Tensor mergeHeads(const torch::Tensor& x) const;

  int64_t heads_, width_;
  bool adaln_;
  torch::nn::LayerNorm norm_self_{nullptr}, norm_cross_{nullptr}, norm_ffn_{nullptr};
  torch::nn::Linear qkv_{nullptr}, self_out_{nullptr};
  torch::nn::Linear cross_q_{nullptr}, cross_k_{nullptr}, cross_v_{nullptr}, cross_out_{nullptr};
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr};
  torch::nn::Dropout dropout_{nullptr};
  torch::nn::Linear modulation_{nullptr};  // adaln: memory_width -> 6 * width, zero-initialised
};
TORCH_MODULE(MTransBlock);

}  // namespace xmogen
