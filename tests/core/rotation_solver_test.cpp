// Rotation solver: positions -> rotations -> FK reproduces the positions within 1 mm, for both
// body plans, on analytic zoo-like clips and on real motion (HumanML3D, CMU BVH, MANN dog BVH);
// quaternions never flip sign between frames and twist never jumps by more than 20 deg.
#include "core/rotation_solver.h"

#include <cstdio>

#include <catch2/catch.hpp>

#include "core/bvh_import.h"
#include "core/clip_io.h"
#include "export_test_clips.h"
#include "test_paths.h"

using namespace xmogen;

namespace {

struct SolveStats {
  double max_fk_error_m = 0;
  double max_twist_jump_deg = 0;
  int sign_flips = 0;
  bool finite = true;
};

// Solves, re-poses by FK and measures: FK error; sign flips (dot(q_t, q_t-1) < 0); twist jump =
// rotation about the bone of this frame's local rotation against the previous frame's carried
// along by the minimal swing (what a skinned limb would show as a sudden roll).
SolveStats solveAndMeasure(const MotionClip& clip, BodyPlan plan) {
  const RestSkeleton rest = fitRestSkeleton(plan, {&clip});
  const JointRotations r = solveRotations(clip, rest);
  const MotionClip back = forwardKinematics(rest, r);
  SolveStats s;
  s.max_fk_error_m = test::maxJointError(clip, back);
  for (int t = 0; t < r.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j) {
      const Quat& q = r.local[t][j];
      s.finite = s.finite && std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) &&
                 std::isfinite(q.z) && std::abs(q.norm() - 1) < 1e-9;
      if (t == 0) continue;
      const Quat& p = r.local[t - 1][j];
      if (q.dot(p) < 0) ++s.sign_flips;
      // Bone axis of the joint: its first child with length, else no twist to measure.
      int child = -1;
      for (int c = 1; c < kNumJoints && child < 0; ++c)
        if (parentOf(c) == j && rest.bones[c - 1] > 1e-5) child = c;
      if (child < 0) continue;
      const Vec3 rd = rest.directions[child - 1];
      const Vec3 l = q.rotate(rd);
      const Quat carried = Quat::fromTo(p.rotate(rd).normalized(), l.normalized()) * p;
      const Quat d = q * carried.conjugate();
      const double twist = 2 * std::atan2(dot(Vec3{d.x, d.y, d.z}, l.normalized()), d.w);
      s.max_twist_jump_deg = std::max(s.max_twist_jump_deg, std::abs(radToDeg(wrapAngle(twist))));
    }
  return s;
}

void checkStats(const SolveStats& s, const std::string& what, double tolerance_m = 1e-3) {
  std::printf("rotation solver: %-40s FK error %.4f mm, twist jump %.2f deg, %d sign flips\n",
              what.c_str(), s.max_fk_error_m * 1000, s.max_twist_jump_deg, s.sign_flips);
  INFO(what);
  CHECK(s.finite);
  CHECK(s.max_fk_error_m < tolerance_m);
  CHECK(s.sign_flips == 0);
  CHECK(s.max_twist_jump_deg < 20);
}

}  // namespace

TEST_CASE("rotation solver reproduces zoo-like clips of both body plans", "[rotation]") {
  const auto species = test::zooTestSpecies();
  REQUIRE(species.size() >= 2);
  for (const Species* s : species) {
    for (bool spin : {false, true}) {
      const MotionClip clip = test::zooLikeClip(*s, 120, kFps, spin);
      checkStats(solveAndMeasure(clip, s->plan), s->id + (spin ? " spinning" : ""));
    }
  }
}

TEST_CASE("rotation solver keeps zero-length tail bones finite", "[rotation]") {
  Species s = builtinSpecies().at("tiger");
  for (int j : {kTail1, kTail2, kTail3}) s.bones[j - 1] = 0;
  const MotionClip clip = test::zooLikeClip(s, 40);
  const SolveStats stats = solveAndMeasure(clip, s.plan);
  checkStats(stats, "tiger without a tail");
}

TEST_CASE("rotation solver recovers the rest pose as identity rotations", "[rotation]") {
  const Species& s = builtinSpecies().at("human_adult_man");
  const RestSkeleton rest = restSkeletonOf(s.plan, s.bones);
  MotionClip clip(3);
  for (int t = 0; t < 3; ++t) clip.setFrame(t, rest.positions_m);
  const RestSkeleton fitted = fitRestSkeleton(s.plan, {&clip});
  const JointRotations r = solveRotations(clip, fitted);
  for (int j = 0; j < kNumJoints; ++j) CHECK(r.local[2][j].angle() < 1e-6);
}

TEST_CASE("rotation solver on real motion: HumanML3D, CMU and MANN dog", "[rotation][realdata]") {
  const auto h = test::sharedPath("realdata/human/humanml3d/new_joints/012314.npy");
  if (!h.empty()) checkStats(solveAndMeasure(readClipNpy(h), BodyPlan::kBiped), "HumanML3D 012314");
  const auto cmu = test::sharedPath("realdata/human/cmu_bvh_cgspeed/02_01.bvh");
  if (!cmu.empty()) {
    BvhImportReport rep;
    const MotionClip c = importBvh(cmu, {}, &rep);
    // CMU's LHipJoint/RHipJoint rotate between Hips and our hips; the importer makes the pelvis
    // a rigid piece (core/bvh_import.cpp), so a rigid skeleton reproduces the clip exactly.
    checkStats(solveAndMeasure(c, rep.plan), "CMU 02_01 (importBvh)", 1e-3);
  }
  const auto dog = test::sharedPath("realdata/animals/dog_mann_bvh/D1_010_KAN01_004.bvh");
  if (!dog.empty()) {
    BvhImportReport rep;
    const MotionClip c = importBvh(dog, {}, &rep);
    REQUIRE(rep.plan == BodyPlan::kQuadruped);
    checkStats(solveAndMeasure(c, rep.plan), "MANN dog D1_010_KAN01_004 (importBvh)");
  }
}

TEST_CASE("rotation resampling keeps source frames and sign continuity", "[rotation]") {
  const Species& s = builtinSpecies().at("dog_labrador");
  const MotionClip clip = test::zooLikeClip(s, 41);
  const RestSkeleton rest = fitRestSkeleton(s.plan, {&clip});
  const JointRotations r = solveRotations(clip, rest);
  const JointRotations r60 = resampleRotations(r, kFps, 60);
  REQUIRE(r60.frames == 121);
  const MotionClip back = forwardKinematics(rest, r60);
  double worst = 0;
  for (int t = 0; t < clip.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j)
      worst = std::max(worst, (back.joint(3 * t, j) - clip.joint(t, j)).norm());
  CHECK(worst < 1e-3);
  for (int t = 1; t < r60.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j) CHECK(r60.local[t][j].dot(r60.local[t - 1][j]) >= 0);
}
