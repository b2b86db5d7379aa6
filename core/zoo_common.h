// Building blocks shared by the biped and quadruped synthesisers of the procedural zoo.
// A pose is built in the subject's body frame by placing bones along directions scaled by the
// species' exact bone lengths (and legs by two-bone IK), so bone lengths never drift.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "core/skeleton.h"
#include "core/vec3.h"

namespace xmogen {

using Pose = std::array<Vec3, kNumJoints>;

// Places joint j at parent(j) + dir.normalized() * length of bone j.
inline void placeBone(Pose& pose, const BoneLengths& bones, int joint, const Vec3& dir) {
  pose[joint] = pose[parentOf(joint)] + dir.normalized() * bones[joint - 1];
}

// Smooth 0->1 ramp on [0,1] with zero slope at both ends.
inline double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}
// Smoother ramp (zero first and second derivatives at the ends).
inline double smootherstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}
// 0 -> 1 -> 0 bump on [0,1].
inline double bump(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return std::sin(kPi * t) * std::sin(kPi * t);
}

// Rotates a direction about an arbitrary unit axis (Rodrigues).
inline Vec3 rotateAbout(const Vec3& v, const Vec3& unit_axis, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return v * c + cross(unit_axis, v) * s + unit_axis * (dot(unit_axis, v) * (1.0 - c));
}

// Body frame -> world: rotate by the heading about +y, then translate by the root's ground point.
inline Vec3 bodyToWorld(const Vec3& p, double heading_rad, const Vec3& ground_origin) {
  return rotateY(p, heading_rad) + ground_origin;
}

}  // namespace xmogen
