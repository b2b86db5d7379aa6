#include "core/skeleton.h"

#include "core/species_table.h"

#include <catch2/catch.hpp>

using namespace xmogen;

TEST_CASE("joint table: parents precede children and mirrors are symmetric", "[skeleton]") {
  const auto& t = jointTable();
  CHECK(t[0].parent == -1);
  for (int j = 1; j < kNumJoints; ++j) {
    CHECK(t[j].parent >= 0);
    CHECK(t[j].parent < j);
    CHECK(t[t[j].mirror].mirror == j);
  }
  // HumanML3D parents for joints 0-21 (DESIGN §2) and the tail chain.
  const int expected[kNumJoints] = {-1, 0, 0,  0,  1,  2,  3,  4,  5,  6, 7,  8, 9,
                                    9,  9, 12, 13, 14, 16, 17, 18, 19, 0, 22, 23};
  for (int j = 0; j < kNumJoints; ++j) CHECK(parentOf(j) == expected[j]);
  CHECK(jointIndex("left_wrist") == kLeftWrist);
  CHECK(jointIndex("no_such_joint") == -1);
}

TEST_CASE("rest pose: FK from bone lengths gives back the bone lengths", "[skeleton]") {
  for (BodyPlan plan : {BodyPlan::kBiped, BodyPlan::kQuadruped}) {
    BoneLengths b{};
    // Different length per bone, equal on the two sides (so the pose faces straight ahead).
    for (int j = 1; j < kNumJoints; ++j)
      b[j - 1] = 0.05 + 0.01 * std::min(j, jointTable()[j].mirror);
    const auto pose = restPose(plan, b);
    const BoneLengths back = boneLengthsOf(pose.data());
    for (int i = 0; i < kNumBones; ++i) CHECK(back[i] == Approx(b[i]).margin(1e-12));
    double min_y = 1e9;
    for (const Vec3& p : pose) min_y = std::min(min_y, p.y);
    CHECK(min_y == Approx(0).margin(1e-12));
    // Rest pose faces +Z.
    CHECK(facingHeading(pose.data()) == Approx(0).margin(1e-9));
  }
}

TEST_CASE("rest pose: left side is +X, biped stands up, quadruped spine runs along +Z",
          "[skeleton]") {
  BoneLengths b{};
  b.fill(0.2);
  const auto biped = restPose(BodyPlan::kBiped, b);
  CHECK(biped[kLeftWrist].x > 0.5);
  CHECK(biped[kRightWrist].x < -0.5);
  CHECK(biped[kHead].y > biped[kPelvis].y + 0.5);
  const auto quad = restPose(BodyPlan::kQuadruped, b);
  CHECK(quad[kSpine3].z > quad[kPelvis].z + 0.5);
  CHECK(quad[kHead].z > quad[kSpine3].z);
  CHECK(quad[kTail3].z < quad[kPelvis].z);
  CHECK(quad[kLeftWrist].y < quad[kSpine3].y - 0.3);
}

TEST_CASE("facing heading follows a yaw rotation of the pose", "[skeleton]") {
  BoneLengths b{};
  b.fill(0.2);
  const auto pose = restPose(BodyPlan::kBiped, b);
  for (double deg : {-170.0, -90.0, 30.0, 135.0}) {
    std::array<Vec3, kNumJoints> turned;
    for (int j = 0; j < kNumJoints; ++j) turned[j] = rotateY(pose[j], degToRad(deg));
    CHECK(facingHeading(turned.data()) == Approx(degToRad(deg)).margin(1e-9));
  }
}

TEST_CASE("rest pose: every quadruped of the table stands on all four feet", "[skeleton]") {
  for (const Species& s : builtinSpecies().all()) {
    if (s.plan != BodyPlan::kQuadruped) continue;
    const auto p = restPose(s.plan, s.bones);
    INFO(s.id << " feet at " << p[kLeftFoot].y << " (hind), " << p[kLeftWrist].y << " (fore)");
    // Within 2% of the withers height, unless the trunk would have to pitch more than 35 deg.
    CHECK(std::abs(p[kLeftFoot].y - p[kLeftWrist].y) < 0.02 * s.shoulder_height_m);
    CHECK(p[kSpine3].z > p[kPelvis].z);
  }
}
