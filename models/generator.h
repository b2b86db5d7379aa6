// Stage 2 of X-MoGen (DESIGN §4): M-Trans, the text-conditioned masked transformer over the AE's
// latent tokens, and the flow head that turns a token's hidden state into a latent by integrating
// a velocity field. This header is the contract between the generator, its training
// (models/gen_training.h) and the Sampler (models/sampler.h).
//
// Sequence: [p; z_1 .. z_L] where p = Linear(T-pose P, 25x3, metres) is the T-pose token and z_i
// are the (normalised) latent tokens, masked ones replaced by the learned [M] token. Each block:
// self-attention over the sequence, cross-attention to K,V = Proj([s; W]) with the text padding
// mask, FFN (pre-norm, sinusoidal positions). hidden() returns the states of the L motion
// positions only.
//
// The T-pose token sees the pose with its scale made explicit: the 75 joint coordinates relative
// to the pelvis divided by the pose's height h (max y; restPose puts the lowest joint at y = 0),
// plus log h, so Linear(76 -> width) learns proportions and size separately (a cat and a
// giraffe differ by 5x in size, which raw metres would make the proportions' scale).
// Positions: sinusoidal, p at position 0 and z_i at position i (also without the T-pose token).
// Ablations (MTransConfig): use_tpose false drops p; use_words false keeps s alone as memory.
//
// Flow convention (rectified flow): z_tau = (1 - tau) * n + tau * z with n ~ N(0, I); tau = 0 is
// noise, tau = 1 is data; the head predicts v(z_tau, tau, h) with target z - n; the one-step
// clean estimate is z_tau + (1 - tau) * v.
//
// Text memory: the cross-attention keys and values of every block depend on the text only, so a
// generation computes them once (encodeText) and every iteration of the Sampler reuses them.
// The memory is [s; W] (s first, never padded, so every row has a key), LayerNorm-ed, then
// projected by each block's own K and V Linear. The null condition of classifier-free guidance
// is one learned token in the text-feature space (memory length 1), projected the same way; a
// row dropped in encodeText is that token followed by padding, which attends exactly as
// nullText() does. Attention gives padded keys zero weight, and a row with no attended key at
// all a zero output (never NaN).
//
// AdaLN text mode (mtrans.text_mode "adaln", the MARDM-like baseline of issue 5): no
// cross-attention and no word features. The condition is the sentence feature s (or, for the
// null condition and dropped rows, the same learned null token), LayerNorm-ed, through a shared
// Linear(text_width -> width); each block turns it into its shift/scale/gate (mtrans_block.h).
// TextMemory then holds those per-block modulations instead of keys and values (padding is one
// never-padded column, so batch(), concat and select work alike), computed once per text just
// as the keys and values are. The default "cross" mode builds exactly the modules it did before.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "core/skeleton.h"
#include "models/flow_head.h"
#include "models/model_config.h"
#include "models/mtrans_block.h"
#include "models/text_encoder.h"

namespace xmogen {

// Cross-attention keys/values of every M-Trans block for a batch of texts.
struct TextMemory {
  std::vector<torch::Tensor> keys;    // per block: (B, heads, Lw, head_dim)
  std::vector<torch::Tensor> values;  // per block: (B, heads, Lw, head_dim)
  torch::Tensor padding;              // (B, Lw) bool, true = not attended
  // AdaLN text mode only (keys and values then empty): per block (B, 6, width).
  std::vector<torch::Tensor> modulations;
  int64_t batch() const { return padding.defined() ? padding.size(0) : 0; }
  // Rows of `a` then rows of `b` (padded to the longer Lw): the conditional and unconditional
  // halves of a classifier-free-guidance batch in one forward pass.
  static TextMemory concat(const TextMemory& a, const TextMemory& b);
  // Rows `index` (int64 (N,)) of every tensor.
  TextMemory select(const torch::Tensor& index) const;
};

class XMoGenGeneratorImpl : public torch::nn::Module {
 public:
  // config.mtrans, config.flow and config.ae.latent (d) size the model; text_width is D of the
  // text tower's s and W (the tower may be a TorchScript one of another width than config.text).
  XMoGenGeneratorImpl(const ModelConfig& config, int64_t text_width);

  int64_t latentDim() const { return latent_dim_; }
  int64_t width() const { return width_; }

  // Per-channel statistics of the frozen AE's latents on the train split (d,) each; stored as
  // buffers. The transformer and the head work on normalised latents.
  void setLatentStatistics(const torch::Tensor& mean, const torch::Tensor& std);
  torch::Tensor normalizeLatents(const torch::Tensor& z) const;    // (..., d)
  torch::Tensor denormalizeLatents(const torch::Tensor& z) const;  // (..., d)

  // Text memory of a batch (Lw = 1 + words, or 1 without use_words or in AdaLN mode, where the
  // words are not read). `drop` (B,) bool, optional: rows that get the null condition
  // (condition dropout in training).
  // Differentiable in the text features (they are frozen, but the projections are trained).
  TextMemory encodeText(const TextFeatures& text, const torch::Tensor& drop = {});
  // The null condition for `batch` rows (Lw = 1).
  TextMemory nullText(int64_t batch);

  // tokens (B, L, d) normalised latents; masked (B, L) bool, true where the [M] token replaces
  // the token; tpose (B, 25, 3) metres (may be undefined without use_tpose); valid (B, L) bool,
  // optional, false at padding positions of a batch of different lengths (not attended as keys;
  // their own outputs are meaningless). Returns (B, L, width). std::invalid_argument naming the
  // argument for a wrong shape or dtype.
  torch::Tensor hidden(const torch::Tensor& tokens, const torch::Tensor& masked,
                       const torch::Tensor& tpose, const TextMemory& memory,
                       const torch::Tensor& valid = {});

  // Flow head: z_tau (N, d), tau (N,) in [0, 1], h (N, width) -> v (N, d).
  torch::Tensor velocity(const torch::Tensor& z_tau, const torch::Tensor& tau,
                         const torch::Tensor& h);
  // The flow head arranged for inference (per-token context, one time MLP row per call, stacked
  // modulations); the same velocity as velocity() up to float rounding. A snapshot of the
  // current weights.
  FlowHeadInference headInference() const;

  // Submodules and buffers below are the implementation's business (models/generator.cpp); the
  // public interface above is what other files may rely on.
 private:
  // (B, Lw, text_width) memory input and (B, Lw) padding -> per-block keys and values.
  TextMemory project(const torch::Tensor& memory, const torch::Tensor& padding);
  // AdaLN mode: (B, text_width) conditions -> per-block modulations.
  TextMemory modulate(const torch::Tensor& condition);

  int64_t latent_dim_, width_, text_width_;
  bool use_words_, use_tpose_;
  bool adaln_;                           // mtrans.text_mode == "adaln"
  torch::nn::Linear tpose_in_{nullptr};  // 76 T-pose features -> width (absent without use_tpose)
  torch::nn::Linear token_in_{nullptr};  // d -> width
  torch::Tensor mask_token_;             // (d,) [M], in the normalised latent space
  torch::Tensor null_text_;              // (1, 1, text_width): the null condition's memory token
  torch::nn::LayerNorm memory_norm_{nullptr};
  torch::nn::Linear condition_in_{nullptr};  // adaln: text_width -> width (absent for cross)
  torch::nn::ModuleList blocks_{nullptr};    // MTransBlock
  torch::nn::LayerNorm final_norm_{nullptr};
  FlowHead head_{nullptr};
  torch::Tensor latent_mean_, latent_std_;  // (d,) buffers
};
TORCH_MODULE(XMoGenGenerator);

// T-pose tensors for the T-pose token: (B, 25, 3) metres from (B, 24) bone lengths and each
// row's body plan (core restPose).
torch::Tensor tposeTensor(const torch::Tensor& bones, const std::vector<BodyPlan>& plans);
torch::Tensor tposeTensor(const std::vector<BoneLengths>& bones,
                          const std::vector<BodyPlan>& plans);

}  // namespace xmogen
