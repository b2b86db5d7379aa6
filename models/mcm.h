// MCM, the morphology consistency module of X-MoGen (DESIGN §4): reads a latent motion sequence
// and says which skeleton performs it. A GRU runs over the (B, L, d) AE latents; its final state
// goes through an MLP to the 24 bone lengths. Trained on latents of the frozen AE, then frozen
// itself; stage 2 uses it as a guidance loss on the generator's clean estimates.
//
// The MLP predicts bone lengths standardised with the train split's per-bone mean and spread
// (buffers, saved with the weights), so every bone weighs alike in the loss whatever its size;
// forward() returns metres.
#pragma once

#include <torch/torch.h>

#include "models/model_config.h"

namespace xmogen {

class McmImpl : public torch::nn::Module {
 public:
  // `latent` = d of the AE; `bone_mean`/`bone_std` (24,) metres from the train split
  // (undefined = 0 and 1).
  McmImpl(const McmConfig& config, int latent, torch::Tensor bone_mean = {},
          torch::Tensor bone_std = {});

  // (B, L, d) -> (B, 24) bone lengths, metres.
  torch::Tensor forward(const torch::Tensor& latents);
  // (B, L, d) -> (B, 24) standardised bone lengths (what the loss compares). `lengths` (B,)
  // int64, optional: row b is read on its first lengths[b] positions only (the GRU is causal,
  // so its state there never saw the padding after it); one pass for rows of any lengths.
  torch::Tensor forwardStandardized(const torch::Tensor& latents,
                                    const torch::Tensor& lengths = {});
  // MSE between predicted and true (B, 24) bone lengths, in standardised units.
  torch::Tensor loss(const torch::Tensor& latents, const torch::Tensor& bones,
                     const torch::Tensor& lengths = {});

  int latent() const { return latent_; }

 private:
  int latent_;
  torch::nn::GRU gru_{nullptr};
  torch::nn::Sequential head_{nullptr};
  torch::Tensor bone_mean_, bone_std_;  // (24,) buffers, metres
};
TORCH_MODULE(Mcm);

// Per-bone mean and standard deviation (floored at 1 cm so constant bones, such as the zero
// tail of an all-tailless data set, do not blow up) of (N, 24) bone lengths.
std::pair<torch::Tensor, torch::Tensor> boneStatistics(const torch::Tensor& bones);

// Coefficient of determination over all bones: 1 - sum (y - y_hat)^2 / sum (y - mean_bone(y))^2
// for (N, 24) tensors; each bone's own mean is the baseline.
double rSquared(const torch::Tensor& predicted, const torch::Tensor& target);

}  // namespace xmogen
