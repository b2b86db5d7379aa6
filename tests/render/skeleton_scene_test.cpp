// render/skeleton_scene.h: the geometry of a frame, without GL.
#include "render/skeleton_scene.h"

#include <catch2/catch.hpp>

#include "render_fixtures.h"

namespace xmogen::render {
namespace {

TEST_CASE("a frame has one bone per drawn bone and one joint per joint", "[render][scene]") {
  const ClipScene human(test::restClip("human_adult_man", 3), BodyPlan::kBiped);
  const SceneFrame f = human.at(1);
  // A human has no tail: its three zero-length tail bones are not drawn.
  CHECK(f.bones.size() == 21);
  CHECK(f.joints.size() == 22);
  CHECK(f.ghost_bones.empty());
  const ClipScene tiger(test::restClip("tiger", 3), BodyPlan::kQuadruped);
  CHECK(tiger.at(0).bones.size() == 24);
  CHECK(tiger.at(0).joints.size() == 25);
  // Bone radius scales with the figure.
  const ClipScene mouse(test::restClip("brown_rat", 3), BodyPlan::kQuadruped);
  CHECK(mouse.boneRadius() < 0.2f * tiger.boneRadius());
}

TEST_CASE("bones take their body part's colour", "[render][scene]") {
  const ClipScene scene(test::restClip("tiger", 2), BodyPlan::kQuadruped);
  const SceneFrame f = scene.at(0);
  const MotionClip& clip = scene.clip();
  for (const Capsule& bone : f.bones) {
    // Find the child joint of this bone by its end point.
    int child = -1;
    for (int j = 1; j < kNumJoints; ++j)
      if (glm::length(bone.b - glm::vec3(clip.joint(0, j).x, clip.joint(0, j).y,
                                         clip.joint(0, j).z)) < 1e-6f)
        child = j;
    REQUIRE(child > 0);
    CHECK(bone.colour == bodyPartColour(bodyPartOf(child)));
  }
}

TEST_CASE("ghosts sit either side of the playhead and fade with distance", "[render][scene]") {
  const ClipScene scene(test::restClip("tiger", 40, 2.0), BodyPlan::kQuadruped);
  SceneStyle style;
  style.ghosts_before = 2;
  style.ghosts_after = 3;
  style.ghost_step = 5;
  const SceneFrame f = scene.at(20, style);
  CHECK(f.ghost_bones.size() == 5 * 24);
  // At the start of the clip there is nothing before.
  CHECK(scene.at(2, style).ghost_bones.size() == 3 * 24);
  for (const Sphere& s : f.ghost_joints) CHECK(s.colour.a < 1);
  // Fainter with distance from the playhead: the first drawn (farthest before) is fainter
  // than the last drawn (nearest after).
  CHECK(f.ghost_joints.front().colour.a < f.ghost_joints.back().colour.a);
  // Per side, farthest first: before ghosts 2, 1 then after ghosts 3, 2, 1.
  const size_t per = f.ghost_joints.size() / 5;
  const float a_before2 = f.ghost_joints[0].colour.a, a_before1 = f.ghost_joints[per].colour.a;
  const float a_after3 = f.ghost_joints[2 * per].colour.a,
              a_after1 = f.ghost_joints[4 * per].colour.a;
  CHECK(a_before2 < a_before1);
  CHECK(a_after3 < a_after1);
  style.ghosts_before = 9;
  CHECK_THROWS_AS(scene.at(0, style), std::invalid_argument);
}

TEST_CASE("planted feet get contact discs, shadows fade with height, the trail follows the root",
          "[render][scene]") {
  // Still, so that its feet are planted but for the jump (a glide would unplant them anyway).
  MotionClip clip = test::restClip("human_adult_man", 20);
  // Frame 10: the whole figure jumps 1 m up.
  for (int j = 0; j < kNumJoints; ++j) clip.setJoint(10, j, clip.joint(10, j) + Vec3{0, 1.0, 0});
  const ClipScene still(test::restClip("human_adult_man", 20), BodyPlan::kBiped);
  const SceneFrame grounded = still.at(5);
  CHECK(grounded.contacts.size() == footJoints(BodyPlan::kBiped).size());
  const ClipScene jumping(clip, BodyPlan::kBiped);
  const SceneFrame up = jumping.at(10);
  CHECK(up.contacts.empty());
  // Up in the air, the feet cast fainter, wider shadows than on the floor.
  float strongest_up = 0, strongest_down = 0;
  for (const ShadowBlob& s : up.shadows) strongest_up = std::max(strongest_up, s.strength);
  for (const ShadowBlob& s : grounded.shadows)
    strongest_down = std::max(strongest_down, s.strength);
  CHECK(strongest_up < 0.5f * strongest_down);
  REQUIRE(up.trail.size() == 20);
  for (const glm::vec3& p : up.trail) CHECK(p.y == 0);
  CHECK(jumping.at(5).contacts.size() == footJoints(BodyPlan::kBiped).size());
  const ClipScene gliding(test::restClip("human_adult_man", 20, 1.0), BodyPlan::kBiped);
  const SceneFrame glide = gliding.at(10);
  REQUIRE(glide.trail.size() == 20);
  CHECK(glide.trail.back().z - glide.trail.front().z == Approx(1.0).margin(1e-4));
  SceneStyle bare;
  bare.shadows = bare.contacts = bare.trail = false;
  const SceneFrame none = still.at(5, bare);
  CHECK(none.shadows.empty());
  CHECK(none.contacts.empty());
  CHECK(none.trail.empty());
}

TEST_CASE("a clip with a NaN or no frames is refused", "[render][scene]") {
  MotionClip clip = test::restClip("tiger", 4);
  clip.xyz[7] = std::nanf("");
  CHECK_THROWS_WITH(ClipScene(clip, BodyPlan::kQuadruped), Catch::Contains("not finite"));
  CHECK_THROWS_AS(ClipScene(MotionClip(), BodyPlan::kQuadruped), std::invalid_argument);
}

}  // namespace
}  // namespace xmogen::render
