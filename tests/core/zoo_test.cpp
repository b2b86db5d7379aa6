// The procedural zoo as a whole: motion, plan and captions agree, and the motion survives the
// feature representation. The per-plan physics tests live in zoo_biped_test / zoo_quadruped_test.
#include "core/zoo.h"

#include <cmath>
#include <set>

#include <catch2/catch.hpp>

#include "core/motion_features.h"
#include "core/motion_quality.h"
#include "core/species_table.h"

using namespace xmogen;

namespace {

// Heading of every frame, unwrapped so that several full turns accumulate.
std::vector<double> unwrappedHeadings(const MotionClip& clip) {
  std::vector<double> h(clip.frames);
  for (int t = 0; t < clip.frames; ++t) {
    const auto f = clip.frame(t);
    const double raw = facingHeading(f.data());
    h[t] = t == 0 ? raw : h[t - 1] + wrapAngle(raw - h[t - 1]);
  }
  return h;
}

bool contains(const std::string& s, const std::string& word) {
  return s.find(word) != std::string::npos;
}

double maxRoundTripError(const MotionClip& clip) {
  const MotionClip back = decodeFeatures(encodeFeatures(clip), rootStartOf(clip));
  double worst = 0;
  for (int t = 0; t < back.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j)
      worst = std::max(worst, (back.joint(t, j) - clip.joint(t + 1, j)).norm());
  return worst;
}

}  // namespace

TEST_CASE("zoo: every species gets clips of 2-10 s with 2-3 captions", "[zoo]") {
  for (const Species& s : builtinSpecies().all()) {
    for (uint64_t i = 0; i < 3; ++i) {
      const ZooClip c = makeZooClip(s, 11, i);
      INFO(s.id << " clip " << i);
      CHECK(c.species_id == s.id);
      CHECK(c.motion.frames >= 2 * kFps);
      CHECK(c.motion.frames <= 10 * kFps + 1);
      CHECK(c.actions.size() >= 1);
      CHECK(c.actions.size() <= 3);
      CHECK(c.captions.size() >= 2);
      CHECK(c.captions.size() <= 3);
      CHECK(std::set<std::string>(c.captions.begin(), c.captions.end()).size() ==
            c.captions.size());
    }
  }
}

TEST_CASE("zoo: action kinds per body plan (>= 20 biped, >= 15 quadruped)", "[zoo]") {
  CHECK(actionsFor(builtinSpecies().at("human_adult_man")).size() >= 20);
  CHECK(actionsFor(builtinSpecies().at("tiger")).size() >= 15);
  // Elephants neither gallop nor jump.
  const auto elephant = actionsFor(builtinSpecies().at("african_bush_elephant"));
  for (ActionKind k : {ActionKind::kGallop, ActionKind::kJump})
    CHECK(std::find(elephant.begin(), elephant.end(), k) == elephant.end());
}

TEST_CASE("zoo: same seed and index give identical clips, other indices differ", "[zoo]") {
  const Species& tiger = builtinSpecies().at("tiger");
  const ZooClip a = makeZooClip(tiger, 5, 17), b = makeZooClip(tiger, 5, 17);
  CHECK(a.motion.xyz == b.motion.xyz);
  CHECK(a.captions == b.captions);
  const ZooClip c = makeZooClip(tiger, 5, 18);
  CHECK(a.motion.xyz != c.motion.xyz);
}

TEST_CASE("zoo: features round-trip zoo clips of every body plan within 1e-5 m",
          "[zoo][features]") {
  for (const char* id : {"human_adult_man", "human_child_8y", "tiger", "horse", "dog_labrador",
                         "african_bush_elephant", "red_kangaroo", "european_rabbit"}) {
    const Species& s = builtinSpecies().at(id);
    for (uint64_t i = 0; i < 4; ++i) {
      INFO(id << " clip " << i);
      CHECK(maxRoundTripError(makeZooClip(s, 3, i).motion) < 1e-5);
    }
  }
  // Walking in circles: more than 360 degrees of turning in one clip.
  for (const char* id : {"human_adult_woman", "gray_wolf"}) {
    const Species& s = builtinSpecies().at(id);
    ActionSpec circle;
    circle.kind = ActionKind::kWalk;
    circle.duration_s = 9;
    circle.speed_mps = s.gait.walk_speed_mps;
    circle.turn_deg = 420;
    Rng rng(1);
    const MotionClip clip = synthesizeMotion(s, {circle}, rng);
    const auto h = unwrappedHeadings(clip);
    INFO(id << " turned " << radToDeg(h.back() - h.front()) << " deg");
    CHECK(radToDeg(h.back() - h.front()) > 360);
    CHECK(maxRoundTripError(clip) < 1e-5);
  }
}

TEST_CASE("zoo: captions say what the motion does", "[zoo]") {
  int left_turns = 0, right_turns = 0;
  for (const Species& s : builtinSpecies().all()) {
    for (uint64_t i = 0; i < 12; ++i) {
      const ZooClip c = makeZooClip(s, 21, i);
      const auto h = unwrappedHeadings(c.motion);
      double start_s = 0;
      bool any_left = false, any_right = false;
      for (const ActionSpec& a : c.actions) {
        const int t0 = std::min(c.motion.frames - 1, static_cast<int>(std::lround(start_s * kFps)));
        start_s += a.duration_s;
        const int t1 = std::min(c.motion.frames - 1, static_cast<int>(std::lround(start_s * kFps)));
        const double turned_deg = radToDeg(h[t1] - h[t0]);
        INFO(s.id << " clip " << i << " " << actionName(a.kind) << " spec " << a.turn_deg
                  << " deg, turned " << turned_deg << " deg; caption: " << c.captions[0]);
        if (a.turn_deg >= 45) {
          any_left = true;
          ++left_turns;
          CHECK(turned_deg >= 45);
        } else if (a.turn_deg <= -45) {
          any_right = true;
          ++right_turns;
          CHECK(turned_deg <= -45);
        }
      }
      // A caption that names a turn direction must have a turn that way behind it.
      for (const std::string& cap : c.captions) {
        INFO(s.id << " clip " << i << ": " << cap);
        const bool says_turn = contains(cap, "turn") || contains(cap, "curve") ||
                               contains(cap, "circle") || contains(cap, "veer");
        if (says_turn && contains(cap, "left") && !contains(cap, "left hand") &&
            !contains(cap, "left leg") && !contains(cap, "left arm") && !contains(cap, "left foot"))
          CHECK(any_left);
        if (says_turn && contains(cap, "right") && !contains(cap, "right hand") &&
            !contains(cap, "right leg") && !contains(cap, "right arm") &&
            !contains(cap, "right foot"))
          CHECK(any_right);
      }
    }
  }
  // The generator plans turns both ways often enough for the check above to mean something.
  CHECK(left_turns > 20);
  CHECK(right_turns > 20);
}

TEST_CASE("zoo: physically sane across species (shared quality measures)", "[zoo]") {
  double worst_slide = 0, worst_pen = 0, worst_bone = 0;
  for (const Species& s : builtinSpecies().all()) {
    for (uint64_t i = 0; i < 4; ++i) {
      const ZooClip c = makeZooClip(s, 33, i);
      const MotionQuality q = measureMotionQuality(c.motion, footJoints(s.plan));
      INFO(s.id << " clip " << i << " penetration " << q.max_penetration_m << " bone std "
                << q.max_bone_std_m << " contact slide " << q.max_contact_slide_m);
      CHECK(q.max_penetration_m < 0.01);
      CHECK(q.max_bone_std_m < 1e-4);
      // A generic contact detector (no knowledge of the planned stance, the one evaluation uses)
      // agrees with the synthesisers' own stance tests: planted feet slide < 1 cm per frame.
      CHECK(q.max_contact_slide_m < 0.01);
      CHECK(q.skating_share < 0.05);
      CHECK(q.mean_contact_slide_m < 0.003);
      worst_slide = std::max(worst_slide, q.max_contact_slide_m);
      worst_pen = std::max(worst_pen, q.max_penetration_m);
      worst_bone = std::max(worst_bone, q.max_bone_std_m);
      // Bone lengths are the species' own.
      const auto f = c.motion.frame(c.motion.frames / 2);
      const BoneLengths b = boneLengthsOf(f.data());
      for (int k = 0; k < kNumBones; ++k) CHECK(b[k] == Approx(s.bones[k]).margin(1e-4));
    }
  }
  WARN("zoo quality over all species: max contact slide " << worst_slide * 100
                                                          << " cm/frame, "
                                                             "max penetration "
                                                          << worst_pen * 100 << " cm, max bone std "
                                                          << worst_bone << " m");
}
