// Bottlenecks between the motion AE's encoder and decoder, for the compressor comparison of the
// paper (DESIGN §4: "the same backbone with VQ, FSQ and RVQ bottlenecks"). X-MoGen itself uses
// no bottleneck (continuous latents for the flow head); these exist to measure what
// quantisation costs.
//
// All work on (B, L, d) latent sequences and return what the decoder sees plus an auxiliary
// loss. Gradients pass the rounding/lookup with the straight-through estimator
// (q_st = z + (q - z).detach()), so the encoder trains as if the bottleneck were the identity.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

#include "models/model_config.h"

namespace xmogen {

struct BottleneckOutput {
  torch::Tensor z;     // (B, L, d): the latent the decoder sees (straight-through in training)
  torch::Tensor loss;  // scalar auxiliary loss (commitment); 0 for the identity and FSQ
  // Discrete codes, int64: (B, L) for VQ, (B, L, stages) for RVQ, (B, L, d) for FSQ (level
  // index per channel); undefined for the identity.
  torch::Tensor codes;
};

// Common interface; `kind()` is the config name ("none", "vq", "fsq", "rvq").
class BottleneckImpl : public torch::nn::Module {
 public:
  virtual BottleneckOutput forward(const torch::Tensor& z) = 0;
  virtual std::string kind() const = 0;
};

// The AE of the method: passes latents through.
class IdentityBottleneckImpl : public BottleneckImpl {
 public:
  BottleneckOutput forward(const torch::Tensor& z) override;
  std::string kind() const override { return "none"; }
};

// VQ-VAE quantiser with an exponential-moving-average codebook (T2M-GPT's QuantizeEMAReset).
// Why EMA rather than a gradient codebook loss: the codebook follows the encoder without a
// learning rate of its own, and codes unused for a while are re-seeded from current encoder
// outputs, which keeps a small codebook alive on a small data set (dead codes are the usual
// failure of gradient-trained codebooks). The codebook is initialised from the first training
// batch. Updates happen only in training mode (module.is_training()); in eval mode it is a
// pure nearest-neighbour lookup. Loss = commitment * ||z - sg(q)||^2.
class VectorQuantizerImpl : public BottleneckImpl {
 public:
  VectorQuantizerImpl(int codebook_size, int dim, double commitment = 0.25, double decay = 0.99);
  BottleneckOutput forward(const torch::Tensor& z) override;
  std::string kind() const override { return "vq"; }

  // Nearest code of each (N, d) row: indices (N,) int64. No update, no gradient.
  torch::Tensor nearest(const torch::Tensor& flat) const;
  const torch::Tensor& codebook() const { return codebook_; }
  // Fraction of codes picked at least once in the last training batch.
  double lastUsage() const { return last_usage_; }

 private:
  void initialise(const torch::Tensor& flat);
  void emaUpdate(const torch::Tensor& flat, const torch::Tensor& index);

  int codebook_size_, dim_;
  double commitment_, decay_;
  double last_usage_ = 0;
  torch::Tensor codebook_;     // (K, d) buffer
  torch::Tensor code_sum_;     // (K, d) EMA of the sum of assigned vectors
  torch::Tensor code_count_;   // (K,) EMA of the assignment counts
  torch::Tensor initialised_;  // () 0/1, a buffer so a loaded model is not re-initialised
};
TORCH_MODULE(VectorQuantizer);

// Residual VQ: stage k quantises what stages 0..k-1 left over; the decoder sees the sum.
// Each stage is an EMA VectorQuantizer; loss = sum of their commitment terms.
class ResidualVqImpl : public BottleneckImpl {
 public:
  ResidualVqImpl(int stages, int codebook_size, int dim, double commitment = 0.25);
  BottleneckOutput forward(const torch::Tensor& z) override;
  std::string kind() const override { return "rvq"; }
  int stages() const { return static_cast<int>(stages_.size()); }

 private:
  std::vector<VectorQuantizer> stages_;
};
TORCH_MODULE(ResidualVq);

// Finite scalar quantisation (Mentzer et al. 2023): each channel c is bounded with tanh to
// `levels[c]` values, rounded with a straight-through gradient and rescaled to [-1, 1]. No
// codebook, no auxiliary loss, no collapse. Even level counts use the paper's half-step offset.
class FsqImpl : public BottleneckImpl {
 public:
  explicit FsqImpl(std::vector<int> levels);
  BottleneckOutput forward(const torch::Tensor& z) override;
  std::string kind() const override { return "fsq"; }
  const std::vector<int>& levels() const { return levels_; }

 private:
  std::vector<int> levels_;
  torch::Tensor half_width_, offset_, shift_, half_level_;  // (d,) buffers
};
TORCH_MODULE(Fsq);

// From config.bottleneck: "none", "vq", "fsq" (config.fsq_levels for every latent channel),
// "rvq" (config.rvq_levels stages). Throws naming the field and the accepted names otherwise.
std::shared_ptr<BottleneckImpl> makeBottleneck(const MotionAeConfig& config);

}  // namespace xmogen
