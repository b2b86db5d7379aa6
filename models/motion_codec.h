// Clips in and out of the AE's latent space, for generation, inpainting and transitions.
//
// Features row t describes frame t+1 (core/motion_features.h), so a clip of F frames has F-1
// feature rows, and the AE (two stride-2 stages) takes a multiple of 4 of them:
//   encodeClip:   frames 0..F-1 -> rows 0..4L-1 with L = floor((F-1)/4) -> L latent tokens;
//   decodeTokens: L tokens -> 4L rows -> frames 1..4L decoded from the given root start (the
//                 root of the frame before the first row), then every bone set to the species'
//                 length (the AE decodes positions, which need not be exactly rigid).
// Frame 0 of an encoded clip is the root start of its decoding: encode then decode a clip and
// frame i+1 lines up with frame i+1 of the original.
#pragma once

#include <torch/torch.h>

#include "core/feature_stats.h"
#include "core/motion_clip.h"
#include "core/motion_features.h"
#include "core/skeleton.h"
#include "models/motion_ae.h"

namespace xmogen {

class MotionCodec {
 public:
  // `ae` is used in eval mode under InferenceMode; `stats` are the train statistics it was
  // trained with.
  MotionCodec(MotionAe ae, FeatureStats stats);

  // Tokens a clip of `frames` frames encodes to (0 for fewer than 5 frames).
  static int tokensForFrames(int frames) { return frames < 5 ? 0 : (frames - 1) / 4; }
  // Frames that L tokens decode to, not counting the root-start frame.
  static int framesForTokens(int tokens) { return 4 * tokens; }

  // (L, d) raw latents of a clip (std::invalid_argument naming the frame count when it has fewer
  // than 5 frames).
  torch::Tensor encodeClip(const MotionClip& clip);
  // (L, d) raw latents -> 4L frames; `bones` the skeleton to enforce (metres).
  MotionClip decodeTokens(const torch::Tensor& latents, const BoneLengths& bones,
                          const RootStart& start = {});
  // Normalised (rows, 76) features -> the clip of those rows, with bones enforced.
  MotionClip decodeFeatureRows(const torch::Tensor& normalized_rows, const BoneLengths& bones,
                               const RootStart& start = {}) const;

  MotionAe& ae() { return ae_; }
  const FeatureStats& stats() const { return stats_; }

 private:
  MotionAe ae_;
  FeatureStats stats_;
};

}  // namespace xmogen
