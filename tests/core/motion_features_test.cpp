#include "core/motion_features.h"

#include <catch2/catch.hpp>

#include "core/clip_io.h"
#include "core/feature_stats.h"
#include "test_paths.h"

using namespace xmogen;

namespace {

// Largest distance between frame t+1 of `source` and frame t of `decoded`, over all joints.
double maxRoundTripError(const MotionClip& source, const MotionClip& decoded) {
  REQUIRE(decoded.frames == source.frames - 1);
  double worst = 0;
  for (int t = 0; t < decoded.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j)
      worst = std::max(worst, (decoded.joint(t, j) - source.joint(t + 1, j)).norm());
  return worst;
}

double maxBoneLengthError(const MotionClip& source, const MotionClip& decoded) {
  double worst = 0;
  for (int t = 0; t < decoded.frames; ++t) {
    const auto a = decoded.frame(t), b = source.frame(t + 1);
    const BoneLengths la = boneLengthsOf(a.data()), lb = boneLengthsOf(b.data());
    for (int i = 0; i < kNumBones; ++i) worst = std::max(worst, std::abs(la[i] - lb[i]));
  }
  return worst;
}

// A rest pose carried along a circle while spinning: `turns` full turns of heading over `frames`.
MotionClip spinningClip(BodyPlan plan, int frames, double turns) {
  BoneLengths b{};
  for (int j = 1; j < kNumJoints; ++j) b[j - 1] = 0.08 + 0.01 * std::min(j, jointTable()[j].mirror);
  const auto rest = restPose(plan, b);
  MotionClip clip(frames);
  for (int t = 0; t < frames; ++t) {
    const double heading = 2 * kPi * turns * t / (frames - 1);
    const Vec3 offset{1.5 * std::sin(heading), 0.02 * std::sin(0.3 * t),
                      1.5 * (1 - std::cos(heading))};
    for (int j = 0; j < kNumJoints; ++j) clip.setJoint(t, j, rotateY(rest[j], heading) + offset);
  }
  return clip;
}

}  // namespace

TEST_CASE("features: positions -> features -> positions on the real HumanML3D clip",
          "[features][realdata]") {
  const auto path = test::sharedPath("realdata/human/humanml3d/new_joints/012314.npy");
  if (path.empty()) return;
  const MotionClip clip = readClipNpy(path);
  REQUIRE(clip.frames == 170);
  // 22 -> 25 joints: the tail sits on the pelvis.
  CHECK((clip.joint(10, kTail3) - clip.joint(10, kPelvis)).norm() == 0);
  const MotionFeatures f = encodeFeatures(clip);
  REQUIRE(f.rows == 169);
  const MotionClip back = decodeFeatures(f, rootStartOf(clip));
  CHECK(maxRoundTripError(clip, back) < 1e-5);
  CHECK(maxBoneLengthError(clip, back) < 1e-5);
}

TEST_CASE("features: round trip holds through more than 360 degrees of turning", "[features]") {
  for (BodyPlan plan : {BodyPlan::kBiped, BodyPlan::kQuadruped}) {
    const MotionClip clip = spinningClip(plan, 200, 2.6);
    const MotionFeatures f = encodeFeatures(clip);
    double total_turn = 0;
    for (int r = 0; r < f.rows; ++r) total_turn += 2 * f.at(r, kRootYawFeature);
    CHECK(radToDeg(total_turn) == Approx(2.6 * 360).margin(1e-3));  // positive = left
    const MotionClip back = decodeFeatures(f, rootStartOf(clip));
    CHECK(maxRoundTripError(clip, back) < 1e-5);
    CHECK(maxBoneLengthError(clip, back) < 1e-5);
  }
}

TEST_CASE("features: the body-frame part does not depend on where the clip is placed",
          "[features]") {
  const MotionClip clip = spinningClip(BodyPlan::kBiped, 40, 0.4);
  MotionClip moved = clip;
  for (int t = 0; t < clip.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j)
      moved.setJoint(t, j, rotateY(clip.joint(t, j), 1.1) + Vec3{3, 0, -7});
  const MotionFeatures a = encodeFeatures(clip), b = encodeFeatures(moved);
  for (int r = 0; r < a.rows; ++r)
    for (int c = 0; c < kFeatureDim; ++c) CHECK(a.at(r, c) == Approx(b.at(r, c)).margin(1e-5));
  // Decoding from the origin puts the first decoded frame facing where the motion turned to.
  CHECK_THROWS_AS(encodeFeatures(MotionClip(1)), std::invalid_argument);
}

TEST_CASE("feature stats: group-averaged std, normalise/denormalise inverse, save/load",
          "[features]") {
  const MotionClip clip = spinningClip(BodyPlan::kQuadruped, 60, 0.7);
  MotionFeatures f = encodeFeatures(clip);
  const FeatureStats s = FeatureStats::compute({&f});
  for (const auto& [begin, end] : kFeatureGroups)
    for (int c = begin; c < end; ++c) CHECK(s.std[c] == s.std[begin]);
  CHECK(s.std[kRootYawFeature] > 0);
  const MotionFeatures orig = f;
  s.normalize(f);
  double mean0 = 0;
  for (int r = 0; r < f.rows; ++r) mean0 += f.at(r, kRootHeightFeature);
  CHECK(mean0 / f.rows == Approx(0).margin(1e-4));
  s.denormalize(f);
  for (size_t i = 0; i < f.values.size(); ++i)
    CHECK(f.values[i] == Approx(orig.values[i]).margin(1e-5));
  const auto dir = std::filesystem::temp_directory_path() / "xmogen_stats_test";
  s.save(dir);
  const FeatureStats back = FeatureStats::load(dir);
  CHECK(back.mean == s.mean);
  CHECK(back.std == s.std);
}
