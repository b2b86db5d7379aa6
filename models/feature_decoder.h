// The differentiable LibTorch twin of core decodeFeatures (core/motion_features.h): normalised
// features -> denormalise -> integrate the root yaw and velocity -> joint positions. The
// morphological losses (the AE's bone-length term, later the MCM guidance) backpropagate
// through it, so every step is plain tensor algebra (cumsum, sin/cos, no in-place writes).
//
// Layout (DESIGN §2): row t of the features describes frame t+1 of a clip. Decoding row t:
//   position += rotateY(velocity_t, heading before row t);  heading += 2 * yaw_t;
//   joints placed around the root, rotated by the heading after row t.
#pragma once

#include <torch/torch.h>

#include "core/feature_stats.h"

namespace xmogen {

class FeatureDecoder {
 public:
  // Keeps the statistics as (76,) float32 tensors.
  explicit FeatureDecoder(const FeatureStats& stats);
  FeatureDecoder(torch::Tensor mean, torch::Tensor std);

  // (..., 76) normalised -> raw feature units (radians/2, metres).
  torch::Tensor denormalize(const torch::Tensor& x) const;
  torch::Tensor normalize(const torch::Tensor& raw) const;

  // Joint positions of each row in its own facing frame: root at (0, height, 0), joints as the
  // features store them (x/z relative to the root, y absolute). (B, T, 76) normalised ->
  // (B, T, 25, 3). A rigid motion of each frame away from world positions, so bone lengths,
  // heights and foot contacts can be read here without integrating over time.
  torch::Tensor localPositions(const torch::Tensor& x) const;

  // World positions, as core decodeFeatures: (B, T, 76) normalised -> (B, T, 25, 3) metres.
  // `start` (B, 3) = root x, root z, heading (radians) of the frame before row 0 (RootStart);
  // undefined = zeros (frame 0 at the origin facing +Z).
  torch::Tensor positions(const torch::Tensor& x, const torch::Tensor& start = {}) const;

  const torch::Tensor& mean() const { return mean_; }
  const torch::Tensor& std() const { return std_; }

 private:
  torch::Tensor mean_, std_;  // (76,) float32
};

// B(x) per frame: (..., 25, 3) positions -> (..., 24) bone lengths (bone j links parent(j)->j).
// The gradient at a zero-length bone (tail joints of tailless species sit on the pelvis) is
// zero rather than NaN.
torch::Tensor boneLengths(const torch::Tensor& positions);

// (B, T, 76) features -> (B, T, 24) bone lengths through localPositions.
torch::Tensor featureBoneLengths(const FeatureDecoder& decoder, const torch::Tensor& x);

}  // namespace xmogen
