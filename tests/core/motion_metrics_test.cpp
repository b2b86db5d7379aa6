#include "core/motion_metrics.h"

#include <catch2/catch.hpp>

#include <stdexcept>

#include "core/species_table.h"
#include "core/zoo.h"

using namespace xmogen;

namespace {

// `frames` copies of a species' rest pose, each moved by `step * t` (a rigid slide).
MotionClip restClip(const Species& s, int frames, Vec3 step = {}) {
  const auto rest = restPose(s.plan, s.bones);
  MotionClip c(frames);
  for (int t = 0; t < frames; ++t)
    for (int j = 0; j < kNumJoints; ++j) c.setJoint(t, j, rest[j] + step * static_cast<double>(t));
  return c;
}

double meanExistingBone(const BoneLengths& b) {
  double sum = 0;
  int n = 0;
  for (double l : b)
    if (l > 0) sum += l, ++n;
  return sum / n;
}

}  // namespace

TEST_CASE("MME of a clip with its own bone lengths is 0", "[metrics]") {
  for (const char* id : {"human_adult_man", "tiger"}) {
    const Species& s = builtinSpecies().at(id);
    INFO(id);
    // Sliding does not change bone lengths.
    CHECK(meanBoneLengthError(restClip(s, 12, {0.03, 0, 0.01}), s.bones) < 1e-6);
  }
}

TEST_CASE("MME of a clip scaled by 1.1 is 0.1 x the mean existing reference bone", "[metrics]") {
  for (const char* id : {"human_adult_man", "tiger"}) {
    const Species& s = builtinSpecies().at(id);
    MotionClip c = restClip(s, 8);
    for (float& v : c.xyz) v *= 1.1f;
    const double expected = 0.1 * meanExistingBone(s.bones);
    INFO(id << ": expected " << expected << " m (tail bones " << (s.has_tail ? "in" : "left out")
            << ")");
    CHECK(meanBoneLengthError(c, s.bones) == Approx(expected).epsilon(1e-5));
  }
  // A tailless human's tail bones (reference 0) are left out of the mean, not counted as 0 error.
  const Species& human = builtinSpecies().at("human_adult_man");
  REQUIRE_FALSE(human.has_tail);
  REQUIRE(human.bones[kTail1 - 1] == 0);
}

TEST_CASE("MME refuses empty clips and invalid references", "[metrics]") {
  const Species& s = builtinSpecies().at("human_adult_man");
  CHECK_THROWS_AS(meanBoneLengthError(MotionClip{}, s.bones), std::invalid_argument);
  BoneLengths zero{};
  CHECK_THROWS_AS(meanBoneLengthError(restClip(s, 2), zero), std::invalid_argument);
  BoneLengths negative = s.bones;
  negative[3] = -0.1;
  CHECK_THROWS_WITH(meanBoneLengthError(restClip(s, 2), negative),
                    Catch::Contains("reference bone 4") && Catch::Contains(">= 0"));
  MotionClip broken = restClip(s, 3);
  broken.xyz.pop_back();
  CHECK_THROWS_WITH(meanBoneLengthError(broken, s.bones), Catch::Contains("expected frames"));
}

TEST_CASE("foot skating of planted feet is 0 and every foot joint is in contact", "[metrics]") {
  for (const char* id :
       {"human_adult_man", "dog_labrador", "domestic_cat", "african_bush_elephant", "brown_rat"}) {
    const Species& s = builtinSpecies().at(id);
    INFO(id);
    const FootSkating f = footSkating(restClip(s, 10), s.plan);
    CHECK(f.contact_frames == static_cast<int>(footJoints(s.plan).size()) * 9);
    CHECK(f.mean_contact_speed_mps == 0);
    CHECK(f.skating_share == 0);
  }
}

TEST_CASE("foot skating of feet sliding at a known speed equals that speed", "[metrics]") {
  const Species& s = builtinSpecies().at("human_adult_man");
  // 1 m/s along (0.6, 0, 0.8), twice the skating speed for a human-sized body.
  const FootSkating fast = footSkating(restClip(s, 10, Vec3{0.6, 0, 0.8} / kFps), s.plan);
  CHECK(fast.contact_frames == 4 * 9);
  CHECK(fast.mean_contact_speed_mps == Approx(1.0).epsilon(1e-4));
  CHECK(fast.skating_share == 1);
  // 0.2 m/s: contact, measured speed, but below the skating speed.
  const FootSkating slow = footSkating(restClip(s, 10, {0.2 / kFps, 0, 0}), s.plan);
  CHECK(slow.mean_contact_speed_mps == Approx(0.2).epsilon(1e-4));
  CHECK(slow.skating_share == 0);
  // The thresholds scale with the body: 0.3 m/s is a skate for a cat (pelvis 0.28 m), not a man.
  const Species& cat = builtinSpecies().at("domestic_cat");
  CHECK(footSkating(restClip(cat, 10, {0.3 / kFps, 0, 0}), cat.plan).skating_share == 1);
  CHECK(footSkating(restClip(s, 10, {0.3 / kFps, 0, 0}), s.plan).skating_share == 0);
  // The same displacement per frame read at 40 fps is twice as fast.
  const FootSkating at40 = footSkating(restClip(s, 10, {0.2 / kFps, 0, 0}), s.plan, 40);
  CHECK(at40.mean_contact_speed_mps == Approx(0.4).epsilon(1e-4));
}

TEST_CASE("foot skating averages over contact pairs and ignores lifted feet", "[metrics]") {
  const Species& s = builtinSpecies().at("human_adult_man");
  MotionClip c = restClip(s, 5);
  // The right toe slides at 0.8 m/s while the other three foot joints stay planted.
  for (int t = 0; t < c.frames; ++t)
    c.setJoint(t, kRightFoot, c.joint(t, kRightFoot) + Vec3{0.8 / kFps * t, 0, 0});
  FootSkating f = footSkating(c, s.plan);
  CHECK(f.contact_frames == 4 * 4);
  CHECK(f.mean_contact_speed_mps == Approx(0.8 / 4).epsilon(1e-4));
  CHECK(f.skating_share == Approx(0.25));
  // Lift the left ankle 30 cm in frame 2: the pairs (1, 2) and (2, 3) of that joint are not
  // contact.
  c.setJoint(2, kLeftAnkle, c.joint(2, kLeftAnkle) + Vec3{0, 0.3, 0});
  f = footSkating(c, s.plan);
  CHECK(f.contact_frames == 4 * 4 - 2);
  CHECK(f.mean_contact_speed_mps == Approx(0.8 * 4 / 14).epsilon(1e-4));
}

TEST_CASE("foot skating: a zoo walk barely skates, the same walk drifting 1 m/s does",
          "[metrics]") {
  for (const char* id : {"human_adult_woman", "dog_labrador"}) {
    const Species& s = builtinSpecies().at(id);
    ActionSpec walk;
    walk.kind = ActionKind::kWalk;
    walk.duration_s = 4;
    walk.speed_mps = s.gait.walk_speed_mps;
    Rng rng(5);
    const MotionClip clean = synthesizeMotion(s, {walk}, rng);
    MotionClip drifting = clean;
    for (int t = 0; t < drifting.frames; ++t)
      for (int j = 0; j < kNumJoints; ++j)
        drifting.setJoint(t, j, drifting.joint(t, j) + Vec3{1.0 / kFps * t, 0, 0});
    const FootSkating a = footSkating(clean, s.plan), b = footSkating(drifting, s.plan);
    INFO(id << ": clean " << a.mean_contact_speed_mps << " m/s, share " << a.skating_share
            << " over " << a.contact_frames << "; drifting " << b.mean_contact_speed_mps
            << " m/s, share " << b.skating_share);
    CHECK(a.contact_frames > clean.frames);  // feet are down for much of a walk
    CHECK(a.skating_share < 0.1);
    CHECK(b.skating_share > 0.9);
    CHECK(b.mean_contact_speed_mps > a.mean_contact_speed_mps + 0.5);
  }
}

TEST_CASE("foot skating refuses bad fps and malformed clips, one frame has no pairs", "[metrics]") {
  const Species& s = builtinSpecies().at("human_adult_man");
  CHECK_THROWS_AS(footSkating(restClip(s, 3), s.plan, 0), std::invalid_argument);
  CHECK_THROWS_AS(footSkating(MotionClip{}, s.plan), std::invalid_argument);
  const FootSkating one = footSkating(restClip(s, 1), s.plan);
  CHECK(one.contact_frames == 0);
  CHECK(one.mean_contact_speed_mps == 0);
}

TEST_CASE("floor penetration of a clip lowered by 3 cm is 3 cm", "[metrics]") {
  const Species& s = builtinSpecies().at("tiger");
  CHECK(floorPenetration(restClip(s, 6)) == Approx(0).margin(1e-7));
  MotionClip lowered = restClip(s, 6, {0.01, 0, 0});
  for (int t = 0; t < lowered.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j)
      lowered.setJoint(t, j, lowered.joint(t, j) - Vec3{0, 0.03, 0});
  CHECK(floorPenetration(lowered) == Approx(0.03).epsilon(1e-5));
  // Frames above the floor count as 0: half the frames lowered -> half the depth.
  MotionClip half = restClip(s, 6);
  for (int t = 0; t < 3; ++t)
    for (int j = 0; j < kNumJoints; ++j) half.setJoint(t, j, half.joint(t, j) - Vec3{0, 0.03, 0});
  CHECK(floorPenetration(half) == Approx(0.015).epsilon(1e-5));
  CHECK_THROWS_AS(floorPenetration(MotionClip{}), std::invalid_argument);
}

TEST_CASE("MPJPE: a body sliding as a whole has no pose error, a moved joint has its distance",
          "[metrics]") {
  const Species& s = builtinSpecies().at("domestic_cat");
  const MotionClip still = restClip(s, 10), sliding = restClip(s, 10, {0.05, 0, 0.02});
  // Root-relative: the slide of the whole body is not a pose error.
  CHECK(rootRelativeJointError(sliding, still, 0, s.bones) == Approx(0).margin(1e-6));
  // One of the species' joints moved 4 cm in every frame: 4 cm over that joint's share.
  int joints = 0;
  for (double b : s.bones) joints += b > 0;
  MotionClip moved = still;
  const int head = kHead;  // the bone ending at the head exists for every species
  REQUIRE(s.bones[head - 1] > 0);
  for (int t = 0; t < moved.frames; ++t)
    moved.setJoint(t, head, moved.joint(t, head) + Vec3{0, 0.04, 0});
  CHECK(rootRelativeJointError(moved, still, 0, s.bones) == Approx(0.04 / joints).epsilon(1e-5));
  // The offset pairs frame t with frame t + offset: a clip one frame behind itself.
  MotionClip walking(10);
  for (int t = 0; t < walking.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j)
      walking.setJoint(t, j, still.joint(t, j) + Vec3{0, 0, 0.01 * t * (j == head)});
  MotionClip behind(9);
  for (int t = 0; t < 9; ++t) behind.setFrame(t, walking.frame(t + 1));
  CHECK(rootRelativeJointError(behind, walking, 1, s.bones) == Approx(0).margin(1e-6));
  CHECK(rootRelativeJointError(behind, walking, 0, s.bones) > 0.001 / joints);
  // Joints the species lacks (a capybara's tail sits on its pelvis) are not counted.
  const Species& capybara = builtinSpecies().at("capybara");
  MotionClip tail = restClip(capybara, 4), tail_moved = tail;
  for (int t = 0; t < 4; ++t)
    for (int j = kTail1; j < kNumJoints; ++j)
      tail_moved.setJoint(t, j, tail.joint(t, j) + Vec3{0.5, 0, 0});
  CHECK(rootRelativeJointError(tail_moved, tail, 0, capybara.bones) == Approx(0).margin(1e-9));
  CHECK_THROWS_AS(rootRelativeJointError(still, still, 10, s.bones), std::invalid_argument);
  CHECK_THROWS_AS(rootRelativeJointError(still, still, -1, s.bones), std::invalid_argument);
  CHECK_THROWS_AS(rootRelativeJointError(still, still, 0, BoneLengths{}), std::invalid_argument);
}
