// The motion autoencoder of X-MoGen stage 1 (DESIGN §4): a Conv1d encoder with two stride-2
// stages maps (B, T, 76) normalised features to T/4 latent tokens of width d; a decoder with
// nearest-neighbour upsampling and convolutions maps them back. Dilated residual blocks widen
// the receptive field without more downsampling (MARDM / T2M-GPT backbone).
//
// Loss = MSE(x_hat, x) + morph_weight * mean_t ||B(x_hat_t) - B(x_t)||^2 (+ the bottleneck's
// commitment term for VQ/RVQ), where B reads bone lengths through the differentiable feature
// decoder: the morph term is what keeps decoded skeletons of one species from stretching.
//
// Validity rules: 1. T is a positive multiple of 4; 2. inputs have 76 channels; 3. latents
// given to decode() have config.latent channels.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <optional>
#include <vector>

#include "core/feature_stats.h"
#include "models/feature_decoder.h"
#include "models/model_config.h"
#include "models/quantizers.h"

namespace xmogen {

// x + Conv1x1(ReLU(Conv3_dilated(ReLU(x)))): pre-activation residual block on (B, C, T).
class DilatedResBlockImpl : public torch::nn::Module {
 public:
  DilatedResBlockImpl(int channels, int dilation);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Conv1d dilated_{nullptr}, project_{nullptr};
};
TORCH_MODULE(DilatedResBlock);

// (B, 76, T) -> (B, d, T/4).
class MotionEncoderImpl : public torch::nn::Module {
 public:
  explicit MotionEncoderImpl(const MotionAeConfig& config);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Sequential net_{nullptr};
};
TORCH_MODULE(MotionEncoder);

// (B, d, L) -> (B, 76, 4L).
class MotionDecoderImpl : public torch::nn::Module {
 public:
  explicit MotionDecoderImpl(const MotionAeConfig& config);
  torch::Tensor forward(const torch::Tensor& z);

 private:
  torch::nn::Sequential net_{nullptr};
};
TORCH_MODULE(MotionDecoder);

// How the reconstruction MSE weighs the 76 feature dimensions.
//  kUniform: plain MSE (the paper's loss). The root yaw and velocity are 3 of 76 dimensions, so
//    they are learned last (measured on the zoo: yaw barely at all in 1500 tiny steps).
//  kGroupBalanced: each of the four feature groups (yaw, root velocity, height, joints) gets a
//    quarter of the loss, spread evenly over its dimensions; the mean weight stays 1.
enum class ReconWeighting { kUniform, kGroupBalanced };

struct AeOutput {
  torch::Tensor x_hat;       // (B, T, 76) reconstruction, normalised features
  torch::Tensor z;           // (B, T/4, d) latents after the bottleneck
  torch::Tensor codes;       // bottleneck codes (see BottleneckOutput), undefined for "none"
  torch::Tensor recon;       // scalar MSE(x_hat, x)
  torch::Tensor morph;       // scalar mean over frames of ||B(x_hat_t) - B(x_t)||^2, metres^2
  torch::Tensor commitment;  // scalar bottleneck loss (0 for none/fsq)
  torch::Tensor foot;        // scalar footContactLoss, (m/s)^2 (0 when foot_weight is 0)
  torch::Tensor loss;        // recon + morph_weight * morph + foot_weight * foot + commitment
};

class MotionAeImpl : public torch::nn::Module {
 public:
  static constexpr int kDownsampling = 4;  // two stride-2 stages

  // `stats` are the train-split feature statistics; they are kept as buffers (saved with the
  // weights) because the morph loss has to denormalise.
  // The reconstruction weighting is config.recon_weighting unless `weighting` overrides it.
  MotionAeImpl(const MotionAeConfig& config, const FeatureStats& stats,
               std::optional<ReconWeighting> weighting = std::nullopt);

  // (B, T, 76) -> (B, T/4, d): encoder then bottleneck (quantised for vq/fsq/rvq; the
  // bottleneck's codebook updates only in training mode).
  torch::Tensor encode(const torch::Tensor& x);
  // Encoder output before the bottleneck.
  torch::Tensor encodeContinuous(const torch::Tensor& x);
  // (B, L, d) -> (B, 4L, 76).
  torch::Tensor decode(const torch::Tensor& z);
  // Reconstruction and every loss term.
  AeOutput forward(const torch::Tensor& x);

  const MotionAeConfig& config() const { return config_; }
  const FeatureDecoder& featureDecoder() const { return decoder_features_; }
  BottleneckImpl& bottleneck() { return *bottleneck_; }

 private:
  MotionAeConfig config_;
  torch::Tensor mean_, std_;    // (76,) buffers
  torch::Tensor recon_weight_;  // (76,) buffer, mean 1
  FeatureDecoder decoder_features_;
  MotionEncoder encoder_{nullptr};
  std::shared_ptr<BottleneckImpl> bottleneck_;
  MotionDecoder decoder_{nullptr};
};
TORCH_MODULE(MotionAe);

// mean over (B, T) of ||B(a_t) - B(b_t)||^2 for normalised features a, b (B, T, 76).
torch::Tensor morphLoss(const FeatureDecoder& decoder, const torch::Tensor& a,
                        const torch::Tensor& b);

// Foot contacts, the term that keeps planted feet planted (MDM's foot-contact loss, on the
// ground truth's contacts instead of predicted ones): wherever a joint of the ground truth stands
// still near its lowest point in the window (a planted paw, toe or hoof: horizontal step below
// 5 mm/frame within 3 cm of its lowest height), the reconstruction's joint must not move
// horizontally either. World positions (decoded from the same start), so a mismatch between the
// root's velocity and the joints' root-relative positions, the cause of foot skating in this
// representation, is seen. Mean over the contacts of the reconstruction's squared horizontal
// speed (as MDM: the speed itself, not its difference from the ground truth's, which within a
// contact is under 5 mm/frame), (m/s)^2; 0 when the window has none. (B, T, 76) normalised
// features, T >= 2.
torch::Tensor footContactLoss(const FeatureDecoder& decoder, const torch::Tensor& x_hat,
                              const torch::Tensor& x);

}  // namespace xmogen
