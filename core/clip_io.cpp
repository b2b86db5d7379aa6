#include "core/clip_io.h"

#include <cmath>
#include <stdexcept>

namespace xmogen {

namespace {
constexpr int kHumanMl3dJoints = 22;
}

MotionClip clipFromNpy(const NpyArray& a, const std::filesystem::path& source) {
  const auto& s = a.shape;
  if (s.size() != 3 || s[2] != 3 || (s[1] != kNumJoints && s[1] != kHumanMl3dJoints) || s[0] < 1)
    throw std::runtime_error(source.string() +
                             ": expected joint positions of shape (T, 25, 3) or (T, 22, 3) "
                             "with T >= 1");
  const int frames = static_cast<int>(s[0]);
  const int joints = static_cast<int>(s[1]);
  MotionClip clip(frames);
  for (int t = 0; t < frames; ++t) {
    for (int j = 0; j < joints; ++j) {
      const size_t i = (static_cast<size_t>(t) * joints + j) * 3;
      const Vec3 p{a.data[i], a.data[i + 1], a.data[i + 2]};
      clip.setJoint(t, j, p);
      // Checked after narrowing to the clip's float32: a float64 1e300 is finite until then.
      const Vec3 stored = clip.joint(t, j);
      if (!std::isfinite(stored.x) || !std::isfinite(stored.y) || !std::isfinite(stored.z))
        throw std::runtime_error(source.string() + ": frame " + std::to_string(t) + " joint " +
                                 std::to_string(j) +
                                 " is not finite (or beyond float32 range, |v| <= 3.4e38)");
    }
    for (int j = joints; j < kNumJoints; ++j) clip.setJoint(t, j, clip.joint(t, kPelvis));
  }
  return clip;
}

MotionClip readClipNpy(const std::filesystem::path& path) {
  return clipFromNpy(readNpy(path), path);
}

void writeClipNpy(const std::filesystem::path& path, const MotionClip& clip) {
  writeNpyFloat32(path, {clip.frames, kNumJoints, 3}, clip.xyz.data());
}

}  // namespace xmogen
