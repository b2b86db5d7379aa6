#include "core/resample.h"

#include <cmath>
#include <stdexcept>

namespace xmogen {

std::vector<std::vector<Vec3>> resampleFrames(const std::vector<std::vector<Vec3>>& frames,
                                              double src_fps, double dst_fps) {
  if (!(src_fps > 0) || !(dst_fps > 0)) throw std::invalid_argument("resample: fps must be > 0");
  if (frames.empty()) return {};
  const double duration_s = (frames.size() - 1) / src_fps;
  // A hair of tolerance so that exact multiples keep their last frame despite rounding.
  const int out_frames = static_cast<int>(std::floor(duration_s * dst_fps + 1e-9)) + 1;
  std::vector<std::vector<Vec3>> out(out_frames);
  for (int f = 0; f < out_frames; ++f) {
    const double src = f * src_fps / dst_fps;
    const int i = std::min(static_cast<int>(std::floor(src)), static_cast<int>(frames.size()) - 1);
    const int k = std::min(i + 1, static_cast<int>(frames.size()) - 1);
    const double t = src - i;
    out[f].resize(frames[i].size());
    for (size_t j = 0; j < frames[i].size(); ++j) out[f][j] = lerp(frames[i][j], frames[k][j], t);
  }
  return out;
}

MotionClip resampleClip(const MotionClip& clip, double src_fps, double dst_fps) {
  std::vector<std::vector<Vec3>> frames(clip.frames);
  for (int t = 0; t < clip.frames; ++t) {
    const auto f = clip.frame(t);
    frames[t].assign(f.begin(), f.end());
  }
  const auto out = resampleFrames(frames, src_fps, dst_fps);
  MotionClip r(static_cast<int>(out.size()));
  for (int t = 0; t < r.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j) r.setJoint(t, j, out[t][j]);
  return r;
}

}  // namespace xmogen
