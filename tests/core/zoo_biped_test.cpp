// Tests of the biped (human) half of the procedural zoo: every human build, many random plans and
// every action kind on its own, checked against the physical rules of issue 2 and the ActionSpec.
#include "core/zoo_biped.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "core/motion_quality.h"
#include "core/skeleton.h"
#include "core/species_table.h"

using namespace xmogen;

namespace {

std::vector<const Species*> humans() {
  std::vector<const Species*> out;
  for (const Species& s : builtinSpecies().all())
    if (s.plan == BodyPlan::kBiped) out.push_back(&s);
  return out;
}

double legOf(const Species& s) { return s.bones[kLeftKnee - 1] + s.bones[kLeftAnkle - 1]; }
double ankleFlatHeight(const Species& s) {
  return -restDirections(BodyPlan::kBiped)[kLeftFoot - 1].y * s.bones[kLeftFoot - 1];
}

// The documented per-frame bound of zoo_biped.h.
double stepBound_m(const Species& s) { return bipedMaxJointStep_m(s); }

struct Metrics {
  double max_slide_m = 0;      // planted foot joints, horizontal motion per frame
  double min_y_m = 1e9;        // lowest joint over the clip
  double max_bone_std_m = 0;   // std over time of any bone
  double max_bone_err_m = 0;   // |length - species bone| in any frame
  double max_step_m = 0;       // largest joint displacement between two frames
  double frame0_offset_m = 0;  // pelvis x/z at frame 0
  double frame0_heading_deg = 0;
};

Metrics measure(const Species& sp, const MotionClip& clip) {
  Metrics m;
  const int T = clip.frames;
  const double flat[4] = {ankleFlatHeight(sp), ankleFlatHeight(sp), 0.0, 0.0};
  const int feet[4] = {kLeftAnkle, kRightAnkle, kLeftFoot, kRightFoot};
  std::vector<double> sum(kNumBones, 0), sum2(kNumBones, 0);
  for (int t = 0; t < T; ++t) {
    const auto p = clip.frame(t);
    const BoneLengths b = boneLengthsOf(p.data());
    for (int i = 0; i < kNumBones; ++i) {
      sum[i] += b[i];
      sum2[i] += b[i] * b[i];
      m.max_bone_err_m = std::max(m.max_bone_err_m, std::abs(b[i] - sp.bones[i]));
    }
    for (const Vec3& v : p) m.min_y_m = std::min(m.min_y_m, v.y);
    if (t + 1 < T) {
      const auto q = clip.frame(t + 1);
      for (int j = 0; j < kNumJoints; ++j)
        m.max_step_m = std::max(m.max_step_m, (q[j] - p[j]).norm());
      for (int k = 0; k < 4; ++k) {
        const int j = feet[k];
        // Planted: within 1 cm of the joint's flat-foot height in both frames.
        if (p[j].y < flat[k] + 0.01 && q[j].y < flat[k] + 0.01) {
          m.max_slide_m = std::max(m.max_slide_m, std::hypot(q[j].x - p[j].x, q[j].z - p[j].z));
        }
      }
    }
  }
  for (int i = 0; i < kNumBones; ++i) {
    const double mean = sum[i] / T;
    m.max_bone_std_m =
        std::max(m.max_bone_std_m, std::sqrt(std::max(0.0, sum2[i] / T - mean * mean)));
  }
  const auto f0 = clip.frame(0);
  m.frame0_offset_m = std::hypot(f0[kPelvis].x, f0[kPelvis].z);
  m.frame0_heading_deg = radToDeg(facingHeading(f0.data()));
  return m;
}

// Unwrapped facing heading (degrees) of every frame.
std::vector<double> headings(const MotionClip& clip) {
  std::vector<double> h(clip.frames);
  double prev = 0, acc = 0;
  for (int t = 0; t < clip.frames; ++t) {
    const auto p = clip.frame(t);
    const double a = facingHeading(p.data());
    acc += t == 0 ? a : wrapAngle(a - prev);
    prev = a;
    h[t] = radToDeg(acc);
  }
  return h;
}

struct Window {
  int f0, f1;  // frames [f0, f1)
};
std::vector<Window> windows(const std::vector<ActionSpec>& plan) {
  std::vector<Window> w;
  int f = 0;
  for (const ActionSpec& a : plan) {
    const int n = std::max(1, static_cast<int>(std::lround(a.duration_s * kFps)));
    w.push_back({f, f + n});
    f += n;
  }
  return w;
}

// No pops where actions meet: the largest frame-to-frame acceleration (second difference) of any
// body joint near a boundary, relative to 1 cm/frame^2 plus the largest one elsewhere in the
// clip. Feet are left out: a step that starts or ends near a boundary is not a blend.
double boundaryPop(const std::vector<ActionSpec>& plan, const MotionClip& clip) {
  const auto w = windows(plan);
  double near = 0, far = 0;
  for (int t = 1; t + 1 < clip.frames; ++t) {
    bool at_boundary = false;
    for (size_t i = 1; i < w.size(); ++i) at_boundary = at_boundary || std::abs(t - w[i].f0) <= 5;
    for (int j = 0; j < 22; ++j) {
      if (j == kLeftAnkle || j == kRightAnkle || j == kLeftFoot || j == kRightFoot) continue;
      const double acc =
          (clip.joint(t + 1, j) - clip.joint(t, j) * 2.0 + clip.joint(t - 1, j)).norm();
      (at_boundary ? near : far) = std::max(at_boundary ? near : far, acc);
    }
  }
  return near / (far + 0.01);
}

Vec3 pelvisAt(const MotionClip& c, int t) { return c.joint(std::min(t, c.frames - 1), kPelvis); }
double horizDist(const Vec3& a, const Vec3& b) { return std::hypot(a.x - b.x, a.z - b.z); }

// Mean ground speed of the pelvis over [f0, f1), measured on 0.25 s chords so that the lateral
// sway of each step does not count as travel.
double meanSpeed(const MotionClip& c, Window w) {
  const int last = std::min(w.f1, c.frames - 1);
  double path = 0;
  for (int t = w.f0; t < last; t += 5) {
    const Vec3 a = pelvisAt(c, t), b = pelvisAt(c, std::min(t + 5, last));
    path += std::hypot(b.x - a.x, b.z - a.z);
  }
  return path / ((last - w.f0) / static_cast<double>(kFps));
}

bool turns(ActionKind k) {
  return isLocomotion(k) || k == ActionKind::kTurnInPlace || k == ActionKind::kJump;
}

ActionSpec spec(ActionKind k, double dur, double speed = 0, double turn = 0, int reps = 1,
                Side side = Side::kNone) {
  ActionSpec s;
  s.kind = k;
  s.duration_s = dur;
  s.speed_mps = speed;
  s.turn_deg = turn;
  s.repeats = reps;
  s.side = side;
  return s;
}

// Checks every spec-level promise of one clip; returns the worst relative speed error and the
// worst turn error (degrees) it saw.
void checkAgainstPlan(const Species& sp, const std::vector<ActionSpec>& plan,
                      const MotionClip& clip, double* worst_speed_rel, double* worst_turn_deg) {
  const auto w = windows(plan);
  const auto h = headings(clip);
  for (size_t i = 0; i < plan.size(); ++i) {
    const ActionSpec& a = plan[i];
    const int last = std::min(w[i].f1, clip.frames - 1);
    INFO(sp.id << " action " << i << " " << actionName(a.kind) << " speed " << a.speed_mps
               << " turn " << a.turn_deg << " dur " << a.duration_s);
    const double turned = h[last] - h[w[i].f0];
    const double want = turns(a.kind) ? a.turn_deg : 0.0;
    const double turn_err = std::abs(turned - want);
    *worst_turn_deg = std::max(*worst_turn_deg, turn_err);
    CHECK(turn_err <= std::max(10.0, 0.15 * std::abs(want)));
    if (isLocomotion(a.kind)) {
      const double v = meanSpeed(clip, w[i]);
      const double rel = std::abs(v - a.speed_mps) / a.speed_mps;
      *worst_speed_rel = std::max(*worst_speed_rel, rel);
      CHECK(rel <= 0.2);
    }
    if (a.kind == ActionKind::kWalkBackward || a.kind == ActionKind::kSidestep) {
      // Direction of travel relative to the facing at the start of the action.
      const Vec3 d = pelvisAt(clip, last) - pelvisAt(clip, w[i].f0);
      const double h0 = degToRad(h[w[i].f0]);
      const Vec3 fwd{std::sin(h0), 0, std::cos(h0)}, left{std::cos(h0), 0, -std::sin(h0)};
      if (a.kind == ActionKind::kWalkBackward) {
        CHECK(dot(d, fwd) < -0.5 * a.speed_mps * a.duration_s);
      } else if (a.side == Side::kBoth) {
        // Back and forth: out to the left, then back near the start.
        double out = 0;
        for (int t = w[i].f0; t <= last; ++t)
          out = std::max(out, dot(pelvisAt(clip, t) - pelvisAt(clip, w[i].f0), left));
        CHECK(out > 0.25 * a.speed_mps * a.duration_s);
        CHECK(std::abs(dot(d, left)) < 0.5 * out);
      } else {
        const double sign = a.side == Side::kRight ? -1.0 : 1.0;
        CHECK(sign * dot(d, left) > 0.5 * a.speed_mps * a.duration_s);
      }
    }
    if (a.kind == ActionKind::kJump) {
      // Count flights: runs of frames with every foot joint clear of the floor.
      int flights = 0;
      bool in_air = false;
      for (int t = w[i].f0; t < last; ++t) {
        double lowest = 1e9;
        for (int j : {kLeftAnkle, kRightAnkle, kLeftFoot, kRightFoot})
          lowest = std::min(lowest, clip.joint(t, j).y);
        const bool air = lowest > 0.02;
        if (air && !in_air) ++flights;
        in_air = air;
      }
      CHECK(flights == a.repeats);
      // Forward distance: speed_mps over the action (0 = on the spot).
      const double moved = horizDist(pelvisAt(clip, last), pelvisAt(clip, w[i].f0));
      if (a.speed_mps > 0) {
        CHECK(moved == Approx(a.speed_mps * a.duration_s).epsilon(0.25));
      } else {
        CHECK(moved < 0.15);
      }
    }
    if (a.kind == ActionKind::kWave) {
      const int wrist = a.side == Side::kLeft ? kLeftWrist : kRightWrist;
      int above = 0;
      for (int t = w[i].f0; t < last; ++t)
        if (clip.joint(t, wrist).y > clip.joint(t, kHead).y) ++above;
      CHECK(above >= 0.3 * (last - w[i].f0));
    }
  }
}

}  // namespace

TEST_CASE("biped zoo: every human build offers at least 20 action kinds", "[zoo][biped]") {
  const auto hs = humans();
  REQUIRE(hs.size() >= 6);
  for (const Species* s : hs) {
    INFO(s->id);
    CHECK(bipedActionsFor(*s).size() >= 20);
  }
}

TEST_CASE("biped zoo: the joint-step bound scales with the build", "[zoo][biped]") {
  const Species& man = builtinSpecies().at("human_adult_man");
  const Species& toddler = builtinSpecies().at("human_toddler_2y");
  CHECK(bipedMaxJointStep_m(toddler) < 0.5 * bipedMaxJointStep_m(man));
  CHECK(bipedMaxJointStep_m(man) < 1.3);  // metres per frame: 26 m/s
  CHECK(bipedMaxJointStep_m(toddler) > 14.0 * legOf(toddler) / kFps - 1e-12);
}

TEST_CASE("biped zoo: random plans are 1-3 actions, 2-10 s, posture-consistent", "[zoo][biped]") {
  std::map<ActionKind, int> seen;
  for (const Species* s : humans()) {
    for (uint64_t seed = 0; seed < 300; ++seed) {
      Rng rng(seed);
      const auto plan = planBipedActions(*s, rng);
      REQUIRE(!plan.empty());
      REQUIRE(plan.size() <= 3);
      double total = 0;
      bool down = false;  // seated or lying
      for (const ActionSpec& a : plan) {
        total += a.duration_s;
        ++seen[a.kind];
        if (a.kind == ActionKind::kStandUp) CHECK(down);
        if (down) {
          const bool ok = a.kind == ActionKind::kStandUp || a.kind == ActionKind::kLookAround ||
                          a.kind == ActionKind::kWave || a.kind == ActionKind::kClap ||
                          a.kind == ActionKind::kStandStill;
          CHECK(ok);
        }
        if (a.kind == ActionKind::kSit || a.kind == ActionKind::kLieDown) down = true;
        if (a.kind == ActionKind::kStandUp) down = false;
        if (isLocomotion(a.kind)) {
          CHECK(a.speed_mps > 0);
          CHECK(a.speed_mps <= s->gait.top_speed_mps + 1e-9);
        }
      }
      CHECK(total >= 2.0 - 1e-9);
      CHECK(total <= 10.0 + 1e-9);
    }
  }
  CHECK(seen.size() >= 25);  // every kind the planner knows shows up
}

TEST_CASE("biped zoo: plans vary pace, direction, repeats and sides", "[zoo][biped]") {
  const Species& man = builtinSpecies().at("human_adult_man");
  std::map<std::pair<ActionKind, Pace>, std::vector<double>> speeds;
  int left = 0, right = 0, arcs_over_360 = 0, side_l = 0, side_r = 0, both = 0;
  std::map<int, int> repeats;
  for (uint64_t seed = 0; seed < 2000; ++seed) {
    Rng rng(seed);
    for (const ActionSpec& a : planBipedActions(man, rng)) {
      if (isLocomotion(a.kind)) speeds[{a.kind, a.pace}].push_back(a.speed_mps);
      if (a.turn_deg > 0) ++left;
      if (a.turn_deg < 0) ++right;
      if (std::abs(a.turn_deg) > 360) ++arcs_over_360;
      side_l += a.side == Side::kLeft;
      side_r += a.side == Side::kRight;
      both += a.side == Side::kBoth;
      if (a.kind == ActionKind::kClap) ++repeats[a.repeats];
    }
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / v.size();
  };
  for (ActionKind k : {ActionKind::kWalk, ActionKind::kTrot, ActionKind::kRun, ActionKind::kGallop,
                       ActionKind::kWalkBackward, ActionKind::kSidestep, ActionKind::kSkip}) {
    INFO(actionName(k));
    const double slow = mean(speeds[{k, Pace::kSlow}]), normal = mean(speeds[{k, Pace::kNormal}]),
                 fast = mean(speeds[{k, Pace::kFast}]);
    CHECK(slow > 0);
    CHECK(slow < normal);
    CHECK(normal < fast);
  }
  // Walking pace brackets the build's typical walk; jogs and runs are faster than walks.
  CHECK(mean(speeds[{ActionKind::kWalk, Pace::kNormal}]) ==
        Approx(man.gait.walk_speed_mps).epsilon(0.1));
  CHECK(mean(speeds[{ActionKind::kRun, Pace::kSlow}]) > man.gait.trot_speed_mps);
  CHECK(left > 100);
  CHECK(right > 100);
  CHECK(arcs_over_360 > 10);
  CHECK(side_l > 100);
  CHECK(side_r > 100);
  CHECK(both > 10);
  CHECK(repeats.size() >= 4);
}

TEST_CASE("biped zoo: random clips are physically sane and do what the plan says", "[zoo][biped]") {
  Metrics worst;
  double worst_speed = 0, worst_turn = 0, worst_shared_slide = 0, worst_pop = 0;
  for (const Species* s : humans()) {
    for (uint64_t seed = 0; seed < 300; ++seed) {
      Rng plan_rng(seed * 7 + 1), motion_rng(seed * 7 + 2);
      const auto plan = planBipedActions(*s, plan_rng);
      const MotionClip clip = synthesizeBiped(*s, plan, motion_rng);
      INFO(s->id << " seed " << seed);
      REQUIRE(clip.frames >= 40);
      REQUIRE(clip.frames <= 200);
      const Metrics m = measure(*s, clip);
      CHECK(m.max_slide_m < 0.01);
      CHECK(m.min_y_m > -0.01);
      CHECK(m.max_bone_std_m < 1e-4);
      CHECK(m.max_bone_err_m < 1e-4);
      CHECK(m.max_step_m < stepBound_m(*s));
      CHECK(m.frame0_offset_m < 1e-4);
      CHECK(std::abs(m.frame0_heading_deg) < 1.0);
      checkAgainstPlan(*s, plan, clip, &worst_speed, &worst_turn);
      const double pop = boundaryPop(plan, clip);
      CHECK(pop < 2.0);
      worst_pop = std::max(worst_pop, pop);
      // The project's shared quality measure (contact = near the joint's lowest height, not
      // rising) must agree.
      const MotionQuality q = measureMotionQuality(clip, footJoints(BodyPlan::kBiped));
      CHECK(q.max_contact_slide_m < 0.01);
      CHECK(q.max_penetration_m < 0.01);
      worst_shared_slide = std::max(worst_shared_slide, q.max_contact_slide_m);
      worst.max_slide_m = std::max(worst.max_slide_m, m.max_slide_m);
      worst.min_y_m = std::min(worst.min_y_m, m.min_y_m);
      worst.max_bone_std_m = std::max(worst.max_bone_std_m, m.max_bone_std_m);
      worst.max_step_m = std::max(worst.max_step_m, m.max_step_m / stepBound_m(*s));
    }
  }
  WARN("random clips: max slide " << worst.max_slide_m * 100 << " cm/frame, min y "
                                  << worst.min_y_m * 100 << " cm, bone std " << worst.max_bone_std_m
                                  << " m, max step/bound " << worst.max_step_m << ", speed err "
                                  << worst_speed * 100 << " %, turn err " << worst_turn
                                  << " deg, shared slide " << worst_shared_slide * 100
                                  << " cm/frame, boundary acceleration ratio " << worst_pop);
}

TEST_CASE("biped zoo: every action kind alone, on every build", "[zoo][biped]") {
  for (const Species* s : humans()) {
    const double walk = s->gait.walk_speed_mps, jog = s->gait.trot_speed_mps;
    const double size = legOf(*s) / 0.859;
    std::vector<std::vector<ActionSpec>> plans = {
        {spec(ActionKind::kWalk, 4, walk)},
        {spec(ActionKind::kWalk, 8, 0.9 * walk, 420)},  // walking in a circle, over 360 degrees
        {spec(ActionKind::kTrot, 4, jog, -90)},
        {spec(ActionKind::kRun, 3.5, 1.3 * jog)},
        {spec(ActionKind::kWalkBackward, 3, 0.5 * walk)},
        {spec(ActionKind::kSidestep, 3, 0.45 * size, 0, 1, Side::kLeft)},
        {spec(ActionKind::kSidestep, 3, 0.45 * size, 0, 1, Side::kRight)},
        {spec(ActionKind::kSidestep, 4, 0.4 * size, 0, 1, Side::kBoth)},
        {spec(ActionKind::kLieDown, 4.5), spec(ActionKind::kSit, 2.5),
         spec(ActionKind::kStandUp, 3)},  // lie down, sit up, stand up
        {spec(ActionKind::kHop, 3, 0.6 * size, 0, 1, Side::kRight)},
        {spec(ActionKind::kStandStill, 1.5), spec(ActionKind::kTurnInPlace, 3, 0, 180)},
        {spec(ActionKind::kTurnInPlace, 4.5, 0, -300)},
        {spec(ActionKind::kJump, 4.5, 0, 0, 3)},
        {spec(ActionKind::kJump, 3.5, 0.5 * size, 0, 2)},
        {spec(ActionKind::kSit, 3), spec(ActionKind::kLookAround, 3),
         spec(ActionKind::kStandUp, 3)},
        {spec(ActionKind::kLieDown, 5), spec(ActionKind::kWave, 2.5, 0, 0, 3, Side::kLeft),
         spec(ActionKind::kStandUp, 2.5)},
        {spec(ActionKind::kWave, 3, 0, 0, 4, Side::kRight), spec(ActionKind::kClap, 3, 0, 0, 5)},
        {spec(ActionKind::kKick, 3.5, 0, 0, 2, Side::kLeft),
         spec(ActionKind::kPunch, 3, 0, 0, 4, Side::kBoth)},
        {spec(ActionKind::kCrouch, 3), spec(ActionKind::kBow, 3),
         spec(ActionKind::kSquat, 4, 0, 0, 2)},
        {spec(ActionKind::kJumpingJacks, 4, 0, 0, 4), spec(ActionKind::kDance, 4)},
        {spec(ActionKind::kRaiseArms, 2.5), spec(ActionKind::kStretch, 4),
         spec(ActionKind::kShake, 2.5)},
        {spec(ActionKind::kWalk, 3, walk, 60), spec(ActionKind::kRun, 3, 1.2 * jog),
         spec(ActionKind::kWave, 2.5, 0, 0, 3, Side::kRight)},
    };
    if (s->hasGait("skip")) plans.push_back({spec(ActionKind::kSkip, 3.5, 1.6 * std::sqrt(size))});
    if (s->gait.top_speed_mps > 1.4 * jog)
      plans.push_back({spec(ActionKind::kGallop, 3, 0.9 * s->gait.top_speed_mps, 30)});
    for (size_t p = 0; p < plans.size(); ++p) {
      Rng rng(1000 + p);
      const MotionClip clip = synthesizeBiped(*s, plans[p], rng);
      INFO(s->id << " plan " << p << " (" << actionName(plans[p][0].kind) << ")");
      const Metrics m = measure(*s, clip);
      CHECK(m.max_slide_m < 0.01);
      CHECK(m.min_y_m > -0.01);
      CHECK(m.max_bone_std_m < 1e-4);
      CHECK(m.max_step_m < stepBound_m(*s));
      double ws = 0, wt = 0;
      checkAgainstPlan(*s, plans[p], clip, &ws, &wt);
    }
  }
}

TEST_CASE("biped zoo: a walk has heel strike, double support and arms against legs",
          "[zoo][biped]") {
  const Species& man = builtinSpecies().at("human_adult_man");
  Rng rng(5);
  const MotionClip clip = synthesizeBiped(man, {spec(ActionKind::kWalk, 6, 1.4)}, rng);
  const double flat = ankleFlatHeight(man);
  int double_support = 0, single = 0, toe_up = 0, against = 0, counted = 0;
  for (int t = 20; t < clip.frames - 20; ++t) {
    const auto p = clip.frame(t);
    const bool l = p[kLeftFoot].y < 0.01 || p[kLeftAnkle].y < flat + 0.01;
    const bool r = p[kRightFoot].y < 0.01 || p[kRightAnkle].y < flat + 0.01;
    if (l && r) ++double_support;
    if (l != r) ++single;
    // Heel strike: the ankle is down but the toes are up.
    for (int s = 0; s < 2; ++s) {
      const int a = s ? kRightAnkle : kLeftAnkle, f = s ? kRightFoot : kLeftFoot;
      if (p[a].y < flat + 0.01 && p[f].y > 0.02) ++toe_up;
    }
    // Left wrist ahead of the pelvis when the right ankle is ahead of the left, and vice versa.
    const double h = facingHeading(p.data());
    const Vec3 fwd{std::sin(h), 0, std::cos(h)};
    const double legs = dot(p[kRightAnkle] - p[kLeftAnkle], fwd);
    const double arms = dot(p[kLeftWrist] - p[kRightWrist], fwd);
    if (std::abs(legs) > 0.2) {
      ++counted;
      if (legs * arms > 0) ++against;
    }
  }
  CHECK(double_support > 0.08 * (clip.frames - 40));
  CHECK(single > 0.4 * (clip.frames - 40));
  CHECK(toe_up > 0);
  CHECK(against > 0.9 * counted);
}

TEST_CASE("biped zoo: a run has flight phases and a walk has none", "[zoo][biped]") {
  const Species& man = builtinSpecies().at("human_adult_man");
  auto airborne = [&](const MotionClip& c) {
    int n = 0;
    for (int t = 10; t < c.frames - 10; ++t) {
      double lowest = 1e9;
      for (int j : {kLeftAnkle, kRightAnkle, kLeftFoot, kRightFoot})
        lowest = std::min(lowest, c.joint(t, j).y);
      if (lowest > 0.015) ++n;
    }
    return n;
  };
  Rng r1(1), r2(2);
  CHECK(airborne(synthesizeBiped(man, {spec(ActionKind::kRun, 4, 4.5)}, r1)) > 10);
  CHECK(airborne(synthesizeBiped(man, {spec(ActionKind::kWalk, 4, 1.4)}, r2)) == 0);
}

TEST_CASE("biped zoo: the same seed gives identical floats", "[zoo][biped]") {
  const Species& woman = builtinSpecies().at("human_adult_woman");
  for (uint64_t seed : {3u, 77u}) {
    Rng p1(seed), p2(seed), m1(seed + 1), m2(seed + 1);
    const auto a = planBipedActions(woman, p1), b = planBipedActions(woman, p2);
    REQUIRE(a.size() == b.size());
    const MotionClip x = synthesizeBiped(woman, a, m1), y = synthesizeBiped(woman, b, m2);
    REQUIRE(x.xyz.size() == y.xyz.size());
    CHECK(std::memcmp(x.xyz.data(), y.xyz.data(), x.xyz.size() * sizeof(float)) == 0);
  }
}

namespace {

double horiz(const Vec3& a, const Vec3& b) { return std::hypot(a.x - b.x, a.z - b.z); }

// Frame t in the body frame of frame t: x left, z forward, relative to the pelvis.
Vec3 local(const MotionClip& c, int t, int j) {
  const auto p = c.frame(t);
  const double h = facingHeading(p.data());
  return rotateY(p[j] - Vec3{p[kPelvis].x, 0, p[kPelvis].z}, -h);
}

// Number of separate runs of frames where pred(t) holds.
template <typename Pred>
int runs(int f0, int f1, Pred pred) {
  int n = 0;
  bool on = false;
  for (int t = f0; t < f1; ++t) {
    const bool p = pred(t);
    if (p && !on) ++n;
    on = p;
  }
  return n;
}

}  // namespace

TEST_CASE("biped zoo: walk cadence and duty factor follow speed and leg length", "[zoo][biped]") {
  for (const char* id : {"human_adult_man", "human_toddler_2y"}) {
    const Species& s = builtinSpecies().at(id);
    Rng rng(9);
    const double v = s.gait.walk_speed_mps;
    const MotionClip c = synthesizeBiped(s, {spec(ActionKind::kWalk, 8, v)}, rng);
    const double flat = ankleFlatHeight(s);
    auto down = [&](int t, int side) {
      return c.joint(t, side ? kRightFoot : kLeftFoot).y < 0.005 ||
             c.joint(t, side ? kRightAnkle : kLeftAnkle).y < flat + 0.005;
    };
    int contacts = 0, strikes = 0;
    for (int t = 20; t < c.frames - 20; ++t) {
      contacts += down(t, 0) + down(t, 1);
      strikes += down(t, 0) && !down(t - 1, 0);
    }
    const double seconds = (c.frames - 40) / static_cast<double>(kFps);
    const double duty = contacts / (2.0 * (c.frames - 40));
    const double stride_hz = strikes / seconds;
    // Alexander: stride = 2.3 h Fr^0.3 with Fr = v^2 / (g h).
    const double h = s.hip_height_m;
    const double predicted_hz = v / (2.3 * h * std::pow(v * v / (9.81 * h), 0.3));
    INFO(id << " duty " << duty << " stride " << stride_hz << " Hz, predicted " << predicted_hz);
    CHECK(duty > 0.52);
    CHECK(duty < 0.75);
    CHECK(stride_hz == Approx(predicted_hz).epsilon(0.2));
    // Vertical bob of a walk: a few centimetres, scaled with leg length.
    double lo = 1e9, hi = -1e9;
    for (int t = 20; t < c.frames - 20; ++t) {
      lo = std::min(lo, c.joint(t, kPelvis).y);
      hi = std::max(hi, c.joint(t, kPelvis).y);
    }
    CHECK(hi - lo > 0.015 * h);
    CHECK(hi - lo < 0.12 * h);
  }
}

TEST_CASE("biped zoo: gestures and postures do what their names say", "[zoo][biped]") {
  for (const char* id : {"human_adult_man", "human_child_8y", "human_toddler_2y"}) {
    const Species& s = builtinSpecies().at(id);
    const double leg = legOf(s);
    const double arm = s.bones[kLeftElbow - 1] + s.bones[kLeftWrist - 1];
    INFO(id);
    Rng rng(21);
    {  // Kick with the left leg, twice: the foot goes up in front, twice; the right stays down.
      const MotionClip c =
          synthesizeBiped(s, {spec(ActionKind::kKick, 3.5, 0, 0, 2, Side::kLeft)}, rng);
      const int kicks = runs(0, c.frames, [&](int t) {
        const Vec3 a = local(c, t, kLeftAnkle);
        return a.z > 0.5 * leg && a.y > 0.45 * leg;
      });
      CHECK(kicks == 2);
      double right_max = 0;
      for (int t = 0; t < c.frames; ++t) right_max = std::max(right_max, c.joint(t, kRightAnkle).y);
      CHECK(right_max < ankleFlatHeight(s) + 0.01);
    }
    {  // Punches with both hands alternate: left, right, left.
      const MotionClip c =
          synthesizeBiped(s, {spec(ActionKind::kPunch, 3, 0, 0, 3, Side::kBoth)}, rng);
      auto out = [&](int t, int wrist, int shoulder) {
        const Vec3 w = local(c, t, wrist), sh = local(c, t, shoulder);
        return w.z - sh.z > 0.8 * arm;
      };
      CHECK(runs(0, c.frames, [&](int t) { return out(t, kLeftWrist, kLeftShoulder); }) == 2);
      CHECK(runs(0, c.frames, [&](int t) { return out(t, kRightWrist, kRightShoulder); }) == 1);
    }
    {  // Claps: the hands meet `repeats` times.
      const MotionClip c = synthesizeBiped(s, {spec(ActionKind::kClap, 3, 0, 0, 4)}, rng);
      const int claps = runs(0, c.frames, [&](int t) {
        return (c.joint(t, kLeftWrist) - c.joint(t, kRightWrist)).norm() < 0.12 * arm;
      });
      CHECK(claps == 4);
    }
    {  // Squats: the pelvis goes down by more than a quarter leg `repeats` times.
      const MotionClip c = synthesizeBiped(s, {spec(ActionKind::kSquat, 5, 0, 0, 3)}, rng);
      const double stand = c.joint(0, kPelvis).y;
      CHECK(runs(0, c.frames, [&](int t) { return c.joint(t, kPelvis).y < stand - 0.25 * leg; }) ==
            3);
    }
    {  // Jumping jacks: feet wide and hands above the head, `repeats` times.
      const MotionClip c = synthesizeBiped(s, {spec(ActionKind::kJumpingJacks, 4, 0, 0, 3)}, rng);
      const double hips = (c.joint(0, kLeftHip) - c.joint(0, kRightHip)).norm();
      const int jacks = runs(0, c.frames, [&](int t) {
        return horiz(c.joint(t, kLeftAnkle), c.joint(t, kRightAnkle)) > hips + 0.3 * leg &&
               c.joint(t, kLeftWrist).y > c.joint(t, kHead).y &&
               c.joint(t, kRightWrist).y > c.joint(t, kHead).y;
      });
      CHECK(jacks == 3);
    }
    {  // Sit, lie down, stand up: pelvis on the floor, then the back on the floor, then standing.
      const MotionClip c =
          synthesizeBiped(s,
                          {spec(ActionKind::kSit, 3), spec(ActionKind::kLieDown, 3),
                           spec(ActionKind::kStandUp, 3.5)},
                          rng);
      const double stand = c.joint(0, kPelvis).y;
      CHECK(c.joint(55, kPelvis).y < 0.3 * stand);
      CHECK(c.joint(55, kSpine3).y > c.joint(55, kPelvis).y + 0.15 * leg);    // sitting up
      CHECK(c.joint(115, kSpine3).y < c.joint(115, kPelvis).y + 0.15 * leg);  // lying back
      CHECK(c.joint(115, kHead).y < 0.35 * stand);
      CHECK(c.joint(c.frames - 1, kPelvis).y > 0.95 * stand);
    }
    {  // Turning on the spot: steps, but the pelvis stays put.
      const MotionClip c = synthesizeBiped(s, {spec(ActionKind::kTurnInPlace, 3, 0, 180)}, rng);
      double wander = 0, step = 0;
      for (int t = 0; t < c.frames; ++t) {
        wander = std::max(wander, horiz(c.joint(t, kPelvis), c.joint(0, kPelvis)));
        step = std::max(step, horiz(c.joint(t, kLeftAnkle), c.joint(0, kLeftAnkle)));
      }
      CHECK(wander < 0.25 * leg);
      CHECK(step > 0.1 * leg);
    }
    {  // Looking around: the head turns well to both sides relative to the shoulders.
      const MotionClip c = synthesizeBiped(s, {spec(ActionKind::kLookAround, 4)}, rng);
      double left = 0, right = 0;
      for (int t = 0; t < c.frames; ++t) {
        const Vec3 face = local(c, t, kHead) - local(c, t, kNeck);
        const double yaw = radToDeg(std::atan2(face.x, face.z));
        left = std::max(left, yaw);
        right = std::min(right, yaw);
      }
      CHECK(left > 25);
      CHECK(right < -25);
    }
    {  // Hopping on the right leg: the left foot stays off the floor in the middle of the hop.
      const MotionClip c =
          synthesizeBiped(s, {spec(ActionKind::kHop, 3, 0.5 * leg, 0, 1, Side::kRight)}, rng);
      double lowest = 1e9;
      for (int t = 15; t < c.frames - 15; ++t) lowest = std::min(lowest, c.joint(t, kLeftFoot).y);
      CHECK(lowest > 0.05 * leg);
    }
    {  // A bow brings the head down and forward.
      const MotionClip c = synthesizeBiped(s, {spec(ActionKind::kBow, 3)}, rng);
      const double head0 = c.joint(0, kHead).y;
      double lowest = 1e9;
      for (int t = 0; t < c.frames; ++t) lowest = std::min(lowest, c.joint(t, kHead).y);
      CHECK(lowest < head0 - 0.1 * leg);
    }
  }
}

TEST_CASE("biped zoo: odd specs still give sane clips", "[zoo][biped]") {
  // Other planners (or a user) may hand over anything: quadruped-only kinds, tiny or long
  // durations, extreme speeds and turns, zero repeats. Nothing may break physically.
  for (const Species* s : humans()) {
    for (uint64_t seed = 0; seed < 40; ++seed) {
      Rng rng(seed + 500);
      std::vector<ActionSpec> plan;
      const int n = 1 + rng.below(3);
      for (int i = 0; i < n; ++i) {
        ActionSpec a;
        a.kind = static_cast<ActionKind>(rng.below(static_cast<int>(ActionKind::kCount)));
        a.duration_s = rng.uniform(0.3, 4.0);
        a.speed_mps = rng.chance(0.3) ? 0.0 : rng.uniform(0.0, s->gait.top_speed_mps);
        a.turn_deg = rng.uniform(-500, 500);
        a.repeats = rng.below(7);
        a.side = static_cast<Side>(rng.below(4));
        a.pace = static_cast<Pace>(rng.below(3));
        plan.push_back(a);
      }
      const MotionClip clip = synthesizeBiped(*s, plan, rng);
      INFO(s->id << " seed " << seed);
      int frames = 0;
      for (const ActionSpec& a : plan)
        frames += std::max(1, static_cast<int>(std::lround(a.duration_s * kFps)));
      REQUIRE(clip.frames == frames);
      bool finite = true;
      for (float v : clip.xyz) finite = finite && std::isfinite(v);
      REQUIRE(finite);
      const Metrics m = measure(*s, clip);
      CHECK(m.min_y_m > -0.01);
      CHECK(m.max_bone_err_m < 1e-4);
      CHECK(m.frame0_offset_m < 1e-4);
      // Very short fast stepping actions (0.3 s of sprint) cannot plant every foot cleanly; a
      // few centimetres at worst.
      CHECK(m.max_slide_m < 0.05);
    }
  }
}
