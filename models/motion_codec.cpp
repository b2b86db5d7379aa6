#include "models/motion_codec.h"

#include <stdexcept>
#include <string>
#include <vector>

#include "core/clip_edit.h"

namespace xmogen {

MotionCodec::MotionCodec(MotionAe ae, FeatureStats stats) : ae_(std::move(ae)), stats_(stats) {
  ae_->eval();
}

torch::Tensor MotionCodec::encodeClip(const MotionClip& clip) {
  const int tokens = tokensForFrames(clip.frames);
  if (tokens < 1) {
    throw std::invalid_argument("clip has " + std::to_string(clip.frames) +
                                " frames; encoding needs at least 5");
  }
  MotionFeatures features = encodeFeatures(clip);
  stats_.normalize(features);
  const int rows = framesForTokens(tokens);
  torch::Tensor x =
      torch::from_blob(features.values.data(), {1, rows, kFeatureDim}, torch::kFloat32).clone();
  c10::InferenceMode guard;
  ae_->eval();
  return ae_->encode(x).squeeze(0).clone();
}

MotionClip MotionCodec::decodeTokens(const torch::Tensor& latents, const BoneLengths& bones,
                                     const RootStart& start) {
  if (latents.dim() != 2 || latents.size(1) != ae_->config().latent) {
    throw std::invalid_argument("latents must be (L, " + std::to_string(ae_->config().latent) +
                                "), got " + std::to_string(latents.dim()) + " dimensions");
  }
  torch::Tensor rows;
  {
    c10::InferenceMode guard;
    ae_->eval();
    rows = ae_->decode(latents.unsqueeze(0).to(torch::kFloat32)).squeeze(0).clone();
  }
  return decodeFeatureRows(rows, bones, start);
}

MotionClip MotionCodec::decodeFeatureRows(const torch::Tensor& normalized_rows,
                                          const BoneLengths& bones, const RootStart& start) const {
  const torch::Tensor rows = normalized_rows.to(torch::kFloat32).contiguous();
  if (rows.dim() != 2 || rows.size(1) != kFeatureDim) {
    throw std::invalid_argument("feature rows must be (T, 76)");
  }
  MotionFeatures features(static_cast<int>(rows.size(0)));
  std::copy(rows.data_ptr<float>(), rows.data_ptr<float>() + rows.numel(), features.values.begin());
  stats_.denormalize(features);
  const MotionClip decoded = decodeFeatures(features, start);
  // Positions from the AE carry its reconstruction error in every bone; the species' skeleton
  // is the one the user asked for, so lengths are set exactly, directions kept.
  return withBoneLengths(decoded, std::vector<BoneLengths>(decoded.frames, bones));
}

}  // namespace xmogen
