#include "core/foot_cleanup.h"

#include <catch2/catch.hpp>

#include "core/motion_quality.h"
#include "core/species_table.h"
#include "core/zoo.h"

using namespace xmogen;

namespace {

// A zoo walk with the whole body drifting sideways by `drift_m` per frame: planted feet now skate
// the way a generated clip's feet can, while the walk itself is intact.
MotionClip skatingWalk(const Species& s, double drift_m) {
  ActionSpec walk;
  walk.kind = ActionKind::kWalk;
  walk.duration_s = 5;
  walk.speed_mps = s.gait.walk_speed_mps;
  Rng rng(3);
  MotionClip c = synthesizeMotion(s, {walk}, rng);
  for (int t = 0; t < c.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j) c.setJoint(t, j, c.joint(t, j) + Vec3{drift_m * t, 0, 0});
  return c;
}

}  // namespace

TEST_CASE("foot cleanup lowers skating without moving the root or changing bones", "[cleanup]") {
  for (const char* id : {"human_adult_woman", "dog_labrador", "horse"}) {
    const Species& s = builtinSpecies().at(id);
    const MotionClip skating = skatingWalk(s, 0.006);
    FootCleanupReport rep;
    const MotionClip clean = cleanFootContacts(skating, s.plan, {}, &rep);
    const MotionQuality before = measureMotionQuality(skating, footJoints(s.plan));
    const MotionQuality after = measureMotionQuality(clean, footJoints(s.plan));
    INFO(id << ": contacts " << rep.contacts << ", mean slide " << before.mean_contact_slide_m
            << " -> " << after.mean_contact_slide_m << " m/frame, skating share "
            << before.skating_share << " -> " << after.skating_share);
    CHECK(rep.contacts >= 4);
    CHECK(after.mean_contact_slide_m < 0.5 * before.mean_contact_slide_m);
    double root_shift = 0;
    for (int t = 0; t < clean.frames; ++t)
      root_shift =
          std::max(root_shift, (clean.joint(t, kPelvis) - skating.joint(t, kPelvis)).norm());
    CHECK(root_shift < 0.02);
    CHECK(after.max_bone_std_m < 1e-4);
    CHECK(after.max_penetration_m < 0.01);
    // Only legs move.
    for (int t = 0; t < clean.frames; ++t)
      for (int j : {kHead, kLeftCollar, kSpine3, kTail3})
        CHECK((clean.joint(t, j) - skating.joint(t, j)).norm() == 0);
  }
}

TEST_CASE("foot cleanup leaves clean motion almost unchanged", "[cleanup]") {
  const Species& s = builtinSpecies().at("human_adult_man");
  const MotionClip walk = skatingWalk(s, 0.0);
  FootCleanupReport rep;
  cleanFootContacts(walk, s.plan, {}, &rep);
  // The zoo's planted feet already stand still; the lock moves them by at most their tiny sway.
  CHECK(rep.max_foot_shift_m < 0.02);
}
