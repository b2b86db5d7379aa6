// A clip of joint positions: (frames, 25, 3) float32, metres, y-up, 20 fps (DESIGN §2).
// This is the editable "raw" form every importer produces and every exporter consumes.
#pragma once

#include <array>
#include <cassert>
#include <vector>

#include "core/skeleton.h"

namespace xmogen {

constexpr int kFps = 20;  // frames per second everywhere inside the system

struct MotionClip {
  int frames = 0;
  std::vector<float> xyz;  // frames * kNumJoints * 3, C order (t, joint, axis)

  MotionClip() = default;
  explicit MotionClip(int num_frames)
      : frames(num_frames), xyz(static_cast<size_t>(num_frames) * kNumJoints * 3, 0.0f) {}

  Vec3 joint(int t, int j) const {
    const float* p = &xyz[(static_cast<size_t>(t) * kNumJoints + j) * 3];
    return {p[0], p[1], p[2]};
  }
  void setJoint(int t, int j, const Vec3& v) {
    float* p = &xyz[(static_cast<size_t>(t) * kNumJoints + j) * 3];
    p[0] = static_cast<float>(v.x);
    p[1] = static_cast<float>(v.y);
    p[2] = static_cast<float>(v.z);
  }
  std::array<Vec3, kNumJoints> frame(int t) const {
    std::array<Vec3, kNumJoints> f;
    for (int j = 0; j < kNumJoints; ++j) f[j] = joint(t, j);
    return f;
  }
  void setFrame(int t, const std::array<Vec3, kNumJoints>& f) {
    for (int j = 0; j < kNumJoints; ++j) setJoint(t, j, f[j]);
  }
  double durationSeconds() const { return static_cast<double>(frames) / kFps; }
};

}  // namespace xmogen
