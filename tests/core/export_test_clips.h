// Zoo-like test clips for the rotation solver and the exporters: the body plan's rest pose with
// analytically rotated limbs (a walk-like swing of legs and arms, bending knees and elbows, a
// twisting spine, a wagging tail, the root moving forward while turning), made by forward
// kinematics so that the exact answer is known. Shared by rotation_solver_test, gltf_export_test
// and bvh_export_test.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "core/rotation_solver.h"
#include "core/species_table.h"

namespace xmogen::test {

// Local rotations for frame t at `fps`: smooth, moderate speeds (peak limb speed about
// 150 deg/s), a full 360 deg turn of the root over `frames` when `spin` is set.
inline JointRotations zooLikeRotations(BodyPlan plan, int frames, double fps, bool spin) {
  JointRotations r;
  r.frames = frames;
  r.root_m.resize(frames);
  r.local.resize(frames);
  const Vec3 x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
  for (int t = 0; t < frames; ++t) {
    const double s = t / fps, w = 2 * kPi * 0.8 * s;  // 0.8 Hz stride
    auto& q = r.local[t];
    const double yaw = spin ? 2 * kPi * t / std::max(1, frames - 1) : 0.4 * std::sin(0.5 * s);
    q[kPelvis] = Quat::fromAxisAngle(y, yaw) * Quat::fromAxisAngle(z, 0.05 * std::sin(w));
    r.root_m[t] = rotateY(Vec3{0, 0, 1.2 * s}, 0.3 * s) + Vec3{0, 0.9 + 0.02 * std::sin(2 * w), 0};
    const double swing = 0.45 * std::sin(w), bend = 0.6 + 0.5 * std::sin(w + 1);
    q[kLeftHip] = Quat::fromAxisAngle(x, -swing) * Quat::fromAxisAngle(z, 0.1);
    q[kRightHip] = Quat::fromAxisAngle(x, swing);
    q[kLeftKnee] = Quat::fromAxisAngle(x, bend);
    q[kRightKnee] = Quat::fromAxisAngle(x, 1.2 - bend);
    q[kLeftAnkle] = Quat::fromAxisAngle(x, -0.3 * std::sin(w));
    q[kSpine1] = Quat::fromAxisAngle(y, 0.2 * std::sin(w));
    q[kSpine2] = Quat::fromAxisAngle(x, 0.1 * std::sin(w));
    q[kSpine3] = Quat::fromAxisAngle(y, -0.25 * std::sin(w));
    q[kNeck] = Quat::fromAxisAngle(x, 0.2 * std::sin(0.7 * w));
    if (plan == BodyPlan::kBiped) {
      q[kLeftShoulder] = Quat::fromAxisAngle(z, -1.1) * Quat::fromAxisAngle(y, swing);
      q[kRightShoulder] = Quat::fromAxisAngle(z, 1.1) * Quat::fromAxisAngle(y, swing);
      q[kLeftElbow] = Quat::fromAxisAngle(y, 0.8 + 0.4 * std::sin(w));
      q[kRightElbow] = Quat::fromAxisAngle(y, -0.8 - 0.4 * std::sin(w));
    } else {
      q[kLeftShoulder] = Quat::fromAxisAngle(x, swing);
      q[kRightShoulder] = Quat::fromAxisAngle(x, -swing);
      q[kLeftElbow] = Quat::fromAxisAngle(x, -0.5 * bend);
      q[kRightElbow] = Quat::fromAxisAngle(x, -0.5 * (1.2 - bend));
    }
    q[kTail1] = Quat::fromAxisAngle(y, 0.6 * std::sin(2 * w));
    q[kTail2] = Quat::fromAxisAngle(y, 0.4 * std::sin(2 * w - 0.5));
  }
  return r;
}

// Positions of the zoo-like motion for a species' bones (tailless species: tail on the pelvis).
inline MotionClip zooLikeClip(const Species& species, int frames, double fps = 20,
                              bool spin = false) {
  const RestSkeleton rest = restSkeletonOf(species.plan, species.bones);
  return forwardKinematics(rest, zooLikeRotations(species.plan, frames, fps, spin));
}

// One human and several quadrupeds (with and without a tail) from the built-in table.
inline std::vector<const Species*> zooTestSpecies() {
  std::vector<const Species*> out;
  bool tailless_quadruped = false, tailed_quadruped = false, biped = false;
  for (const Species& s : builtinSpecies().all()) {
    bool take = false;
    if (s.plan == BodyPlan::kBiped && !biped) take = biped = true;
    if (s.plan == BodyPlan::kQuadruped && s.has_tail && !tailed_quadruped)
      take = tailed_quadruped = true;
    if (s.plan == BodyPlan::kQuadruped && !s.has_tail && !tailless_quadruped)
      take = tailless_quadruped = true;
    if (take) out.push_back(&s);
  }
  return out;
}

// Largest per-joint distance between two clips of the same length, metres.
inline double maxJointError(const MotionClip& a, const MotionClip& b) {
  double worst = 0;
  for (int t = 0; t < std::min(a.frames, b.frames); ++t)
    for (int j = 0; j < kNumJoints; ++j)
      worst = std::max(worst, (a.joint(t, j) - b.joint(t, j)).norm());
  return worst;
}

}  // namespace xmogen::test
