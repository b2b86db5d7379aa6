#include "core/motion_features.h"

#include <cmath>
#include <stdexcept>

namespace xmogen {

namespace {

double headingAt(const MotionClip& clip, int t) {
  Vec3 joints[kNumJoints];
  for (int j = 0; j < kNumJoints; ++j) joints[j] = clip.joint(t, j);
  return facingHeading(joints);
}

}  // namespace

MotionFeatures encodeFeatures(const MotionClip& clip) {
  if (clip.frames < 2)
    throw std::invalid_argument("encodeFeatures: a clip needs at least 2 frames, got " +
                                std::to_string(clip.frames));
  MotionFeatures f(clip.frames - 1);
  double heading = headingAt(clip, 0);
  for (int t = 0; t + 1 < clip.frames; ++t) {
    const double next_heading = headingAt(clip, t + 1);
    // Per-frame yaw increments are far below 180 deg, so wrapping recovers the true turn even
    // when the absolute heading passes +-180 deg (clips that spin several times).
    const double delta = wrapAngle(next_heading - heading);
    // asin of the y component of the yaw quaternion (cos d/2, 0, sin d/2, 0) is d/2.
    f.at(t, kRootYawFeature) = static_cast<float>(std::asin(std::sin(delta / 2)));
    const Vec3 root = clip.joint(t, kPelvis), next_root = clip.joint(t + 1, kPelvis);
    const Vec3 step = rotateY(next_root - root, -heading);
    f.at(t, kRootVelocityFeature) = static_cast<float>(step.x);
    f.at(t, kRootVelocityFeature + 1) = static_cast<float>(step.z);
    f.at(t, kRootHeightFeature) = static_cast<float>(next_root.y);
    for (int j = 1; j < kNumJoints; ++j) {
      const Vec3 p = clip.joint(t + 1, j);
      const Vec3 local = rotateY(Vec3{p.x - next_root.x, 0, p.z - next_root.z}, -next_heading);
      const int c = kJointFeatures + 3 * (j - 1);
      f.at(t, c) = static_cast<float>(local.x);
      f.at(t, c + 1) = static_cast<float>(p.y);
      f.at(t, c + 2) = static_cast<float>(local.z);
    }
    heading = next_heading;
  }
  return f;
}

MotionClip decodeFeatures(const MotionFeatures& f, const RootStart& start) {
  MotionClip clip(f.rows);
  double heading = start.heading_rad;
  double x = start.x, z = start.z;
  for (int t = 0; t < f.rows; ++t) {
    const Vec3 step =
        rotateY(Vec3{f.at(t, kRootVelocityFeature), 0, f.at(t, kRootVelocityFeature + 1)}, heading);
    x += step.x;
    z += step.z;
    heading += 2.0 * f.at(t, kRootYawFeature);
    const Vec3 root{x, f.at(t, kRootHeightFeature), z};
    clip.setJoint(t, kPelvis, root);
    for (int j = 1; j < kNumJoints; ++j) {
      const int c = kJointFeatures + 3 * (j - 1);
      const Vec3 local = rotateY(Vec3{f.at(t, c), 0, f.at(t, c + 2)}, heading);
      clip.setJoint(t, j, Vec3{x + local.x, f.at(t, c + 1), z + local.z});
    }
  }
  return clip;
}

RootStart rootStartOf(const MotionClip& clip, int t) {
  const Vec3 root = clip.joint(t, kPelvis);
  return {root.x, root.z, headingAt(clip, t)};
}

}  // namespace xmogen
