// The prompt checks of the demo's test (issue 6) on zoo clips whose plan says what they do: a
// walk that turns left by 90 degrees reads about 90, a walk travels its speed x duration, a jump
// leaves the floor and a walk never does, on a man, a tiger and a cat.
#include "core/motion_checks.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <catch2/catch.hpp>

#include "core/rng.h"
#include "core/species_table.h"
#include "core/vec3.h"
#include "core/zoo.h"

using namespace xmogen;

namespace {

MotionClip planClip(const char* species, std::vector<ActionSpec> plan, uint64_t seed = 3) {
  Rng rng(seed);
  return synthesizeMotion(builtinSpecies().at(species), plan, rng);
}

ActionSpec walk(const char* species, double seconds, double turn_deg = 0) {
  ActionSpec a;
  a.kind = ActionKind::kWalk;
  a.duration_s = seconds;
  a.speed_mps = builtinSpecies().at(species).gait.walk_speed_mps;
  a.turn_deg = turn_deg;
  return a;
}

ActionSpec jump(int repeats) {
  ActionSpec a;
  a.kind = ActionKind::kJump;
  a.duration_s = 1.5 * repeats;
  a.repeats = repeats;
  return a;
}

// The same clip turned about +Y by `yaw` (positive = counter-clockwise seen from above).
MotionClip turned(const MotionClip& c, double yaw) {
  MotionClip out = c;
  for (int t = 0; t < c.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j) out.setJoint(t, j, rotateY(c.joint(t, j), yaw));
  return out;
}

}  // namespace

TEST_CASE("motion checks: heading change of walks that turn left, right and not at all",
          "[motion_checks]") {
  for (const char* species : {"human_adult_man", "tiger", "domestic_cat"}) {
    INFO(species);
    CHECK(headingChangeDeg(planClip(species, {walk(species, 6, 90)})) == Approx(90).margin(12));
    CHECK(headingChangeDeg(planClip(species, {walk(species, 6, -120)})) == Approx(-120).margin(15));
    CHECK(std::abs(headingChangeDeg(planClip(species, {walk(species, 6)}))) < 8);
  }
  // Unwrapping: a 300-degree arc is 300, not -60.
  CHECK(headingChangeDeg(planClip("human_adult_man", {walk("human_adult_man", 9, 300)})) ==
        Approx(300).margin(20));
}

TEST_CASE("motion checks: forward travel follows the start heading, whatever the clip's yaw",
          "[motion_checks]") {
  const char* man = "human_adult_man";
  const MotionClip straight = planClip(man, {walk(man, 5)});
  const double expected = builtinSpecies().at(man).gait.walk_speed_mps * 5;
  CHECK(forwardTravelM(straight) == Approx(expected).epsilon(0.2));
  CHECK(forwardTravelM(turned(straight, 2.0)) == Approx(forwardTravelM(straight)).margin(0.05));
  // A body facing backwards while moving (turned by pi, then mirrored in time: it walks
  // backwards) travels a negative distance.
  MotionClip reversed = straight;
  for (int t = 0; t < straight.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j)
      reversed.setJoint(t, j, straight.joint(straight.frames - 1 - t, j));
  CHECK(forwardTravelM(reversed) < -0.8 * expected);
  ActionSpec stand;
  stand.kind = ActionKind::kStandStill;
  stand.duration_s = 3;
  CHECK(std::abs(forwardTravelM(planClip(man, {stand}))) < 0.1);
}

TEST_CASE("motion checks: jumps leave the floor, walks do not", "[motion_checks]") {
  for (const char* species : {"human_adult_man", "tiger", "domestic_cat"}) {
    INFO(species);
    const BodyPlan plan = builtinSpecies().at(species).plan;
    CHECK(airborneFrames(planClip(species, {jump(2)}), plan) >= 2);
    CHECK(airborneFrames(planClip(species, {walk(species, 5)}), plan) == 0);
  }
}

TEST_CASE("motion checks: malformed clips and a negative clearance are refused",
          "[motion_checks]") {
  MotionClip empty;
  CHECK_THROWS_AS(headingChangeDeg(empty), std::invalid_argument);
  MotionClip bad(3);
  bad.xyz.pop_back();
  CHECK_THROWS_WITH(forwardTravelM(bad), Catch::Contains("forwardTravelM"));
  const MotionClip ok = planClip("human_adult_man", {walk("human_adult_man", 2)});
  CHECK_THROWS_WITH(airborneFrames(ok, BodyPlan::kBiped, -1), Catch::Contains("clearance_m"));
}
