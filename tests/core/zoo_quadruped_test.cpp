// Tests of the quadruped half of the procedural zoo: the motion must be physically sane (planted
// feet do not slide, nothing under the floor, exact bone lengths, no pops), do what each
// ActionSpec says (turns, speeds, backward, jumps) and plan sensible chains, for every
// quadruped species and many seeds.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include <catch2/catch.hpp>

#include "core/motion_quality.h"
#include "core/species_table.h"
#include "core/zoo_quadruped.h"
#include "core/zoo_quadruped_internal.h"

using namespace xmogen;

namespace {

// Every quadruped of the shipped species table.
const std::vector<Species>& quadrupeds() {
  static const std::vector<Species> all = [] {
    std::vector<Species> out;
    for (const Species& s : builtinSpecies().all())
      if (s.plan == BodyPlan::kQuadruped) out.push_back(s);
    return out;
  }();
  return all;
}

const Species& speciesById(const std::string& id) {
  for (const Species& s : quadrupeds())
    if (s.id == id) return s;
  FAIL("no species " << id);
  return quadrupeds().front();
}

constexpr int kFeet[4] = {kLeftFoot, kRightFoot, kLeftWrist, kRightWrist};

// Seeds per species for the sanity sweep ($QUAD_SEEDS overrides, for long soak runs).
const uint64_t kSeeds =
    std::getenv("QUAD_SEEDS") ? std::strtoull(std::getenv("QUAD_SEEDS"), nullptr, 10) : 24;

// A foot is "in stance" when it is within this height of the floor (metres).
double stanceHeight(const Species& s) { return 0.005 + 0.02 * s.hip_height_m; }

// Largest plausible per-frame displacement of any joint (a pop detector). A swinging foot
// moves up to ~6x the body's speed (it covers a stride in the swing time with a smooth speed
// profile); a jump's flight is ~3x faster than its mean speed; heads and tails whip at a few
// hip heights per second.
double stepBound(const Species& s, const std::vector<ActionSpec>& plan) {
  double v = 0;
  for (const ActionSpec& a : plan) {
    const bool leap = a.kind == ActionKind::kJump || a.kind == ActionKind::kPounce ||
                      a.kind == ActionKind::kRearUp;
    v = std::max(v, std::abs(a.speed_mps) * (leap ? 3.0 : 1.0));
    // Take-off: the body leaves the floor at ~sqrt(2 g H) with H a fraction of the hip height.
    if (leap) v = std::max(v, std::sqrt(9.81 * s.hip_height_m));
  }
  return (6.0 * v + 8.0 * s.hip_height_m + 0.3) / kFps;
}

struct Metrics {
  double max_slide_m = 0, min_y_m = 1e9, max_bone_std_m = 0, max_bone_err_m = 0, max_step_ratio = 0;
  double max_turn_err_deg = 0;  // |turned - turn_deg| over an action, measured from the facing
  double max_turn_excess = 0;   // that error over its allowance max(10 deg, 15%): must be < 1
  double max_speed_err = 0;     // |mean ground speed - speed_mps| / speed_mps per locomotion
  double max_root_accel = 0;    // largest change of pelvis ground velocity between frames, m/s
  std::string where;            // worst offender, for messages
};

std::vector<double> unwrappedHeading(const MotionClip& c) {
  std::vector<double> h(c.frames);
  double prev = 0, acc = 0;
  for (int t = 0; t < c.frames; ++t) {
    const auto f = c.frame(t);
    const double raw = facingHeading(f.data());
    if (t == 0)
      acc = raw;
    else
      acc += wrapAngle(raw - prev);
    prev = raw;
    h[t] = acc;
  }
  return h;
}

void measure(const Species& s, const std::vector<ActionSpec>& plan, const MotionClip& c,
             Metrics& m) {
  const double thr = stanceHeight(s);
  const double bound = stepBound(s, plan);
  std::vector<std::string> act_at;
  for (const ActionSpec& a : plan)
    for (int k = 0; k < std::lround(a.duration_s * kFps); ++k)
      act_at.emplace_back(actionName(a.kind));
  act_at.resize(c.frames, "?");
  std::array<double, kNumBones> sum{}, sum2{};
  for (int t = 0; t < c.frames; ++t) {
    const auto f = c.frame(t);
    const BoneLengths b = boneLengthsOf(f.data());
    for (int i = 0; i < kNumBones; ++i) {
      sum[i] += b[i];
      sum2[i] += b[i] * b[i];
      m.max_bone_err_m = std::max(m.max_bone_err_m, std::abs(b[i] - s.bones[i]));
    }
    for (int j = 0; j < kNumJoints; ++j) {
      if (f[j].y < m.min_y_m && f[j].y < -0.01)
        m.where += std::string(" low:") + jointName(j) + "@" + std::to_string(t) + act_at[t];
      m.min_y_m = std::min(m.min_y_m, f[j].y);
    }
    if (t == 0) continue;
    const auto g = c.frame(t - 1);
    for (int j = 0; j < kNumJoints; ++j) {
      const double r = (f[j] - g[j]).norm() / bound;
      if (r > m.max_step_ratio && r > 1)
        m.where += std::string(" step:") + jointName(j) + "@" + std::to_string(t) + act_at[t] +
                   std::to_string(r).substr(0, 4);
      m.max_step_ratio = std::max(m.max_step_ratio, r);
    }
    for (int j : kFeet) {
      if (f[j].y < thr && g[j].y < thr) {
        const double slide = std::hypot(f[j].x - g[j].x, f[j].z - g[j].z);
        if (slide > m.max_slide_m && slide > 0.01)
          m.where += std::string(" slide:") + jointName(j) + "@" + std::to_string(t) + act_at[t];
        m.max_slide_m = std::max(m.max_slide_m, slide);
      }
    }
  }
  for (int i = 0; i < kNumBones; ++i) {
    const double mean = sum[i] / c.frames;
    const double var = std::max(0.0, sum2[i] / c.frames - mean * mean);
    m.max_bone_std_m = std::max(m.max_bone_std_m, std::sqrt(var));
  }
  // Root (pelvis) ground velocity changes smoothly: no pops at blends.
  for (int t = 2; t < c.frames; ++t) {
    const Vec3 a = c.joint(t - 2, kPelvis), b = c.joint(t - 1, kPelvis), d = c.joint(t, kPelvis);
    const double dvx = (d.x - 2 * b.x + a.x) * kFps, dvz = (d.z - 2 * b.z + a.z) * kFps;
    m.max_root_accel = std::max(m.max_root_accel, std::hypot(dvx, dvz));
  }
  // Per action: heading change and mean ground speed.
  const std::vector<double> head = unwrappedHeading(c);
  int first = 0;
  for (const ActionSpec& a : plan) {
    const int n = std::max(1, static_cast<int>(std::lround(a.duration_s * kFps)));
    const int last = std::min(first + n - 1, c.frames - 1);
    const double turned = radToDeg(head[last] - head[first]);
    const double err = std::abs(turned - a.turn_deg);
    const double allowed = std::max(10.0, 0.15 * std::abs(a.turn_deg));
    m.max_turn_err_deg = std::max(m.max_turn_err_deg, err);
    m.max_turn_excess = std::max(m.max_turn_excess, err / allowed);
    if (isLocomotion(a.kind) && a.speed_mps > 0 && last > first) {
      double path = 0;
      for (int t = first + 1; t <= last; ++t) {
        const Vec3 p = c.joint(t, kPelvis), q = c.joint(t - 1, kPelvis);
        path += std::hypot(p.x - q.x, p.z - q.z);
      }
      const double mean = path / ((last - first) * (1.0 / kFps));
      m.max_speed_err = std::max(m.max_speed_err, std::abs(mean - a.speed_mps) / a.speed_mps);
    }
    first += n;
  }
}

}  // namespace

TEST_CASE("quadruped zoo: physically sane over many seeds and every species", "[zoo][quadruped]") {
  Metrics all;
  double all_contact_slide = 0;
  int clips = 0;
  std::map<ActionKind, int> kinds;
  const auto t0 = std::chrono::steady_clock::now();
  for (const Species& s : quadrupeds()) {
    Metrics m;
    for (uint64_t seed = 0; seed < kSeeds; ++seed) {
      Rng plan_rng = Rng::forStream(seed, 0);
      Rng motion_rng = Rng::forStream(seed, 1);
      const std::vector<ActionSpec> plan = planQuadrupedActions(s, plan_rng);
      const MotionClip c = synthesizeQuadruped(s, plan, motion_rng);
      for (const ActionSpec& a : plan) kinds[a.kind]++;
      INFO(s.id << " seed " << seed);
      REQUIRE(c.frames >= 2 * kFps);
      REQUIRE(c.frames <= 10 * kFps);
      const auto f0 = c.frame(0);
      CHECK(std::abs(f0[kPelvis].x) < 1e-6);
      CHECK(std::abs(f0[kPelvis].z) < 1e-6);
      CHECK(std::abs(radToDeg(facingHeading(f0.data()))) < 1.0);
      Metrics one;
      measure(s, plan, c, one);
      std::string desc;
      for (const ActionSpec& a : plan)
        desc += std::string(actionName(a.kind)) + "(" + std::to_string(a.duration_s) + " s, " +
                std::to_string(a.speed_mps) + " m/s, " + std::to_string(a.turn_deg) + " deg) ";
      INFO(desc << one.where);
      CHECK(one.max_slide_m < 0.01);
      CHECK(one.min_y_m > -0.01);
      CHECK(one.max_bone_std_m < 1e-4);
      CHECK(one.max_step_ratio < 1.0);
      CHECK(one.max_turn_excess < 1.0);
      CHECK(one.max_speed_err < 0.2);
      // Root velocity is blended, never popped: outside leaps it changes by less than
      // 0.5 m/s + 30% of the plan's top speed per frame (measured worst: 0.4 of that).
      bool leap = false;
      double v_top = 0;
      for (const ActionSpec& a : plan) {
        leap |= a.kind == ActionKind::kJump || a.kind == ActionKind::kPounce;
        v_top = std::max(v_top, std::abs(a.speed_mps));
      }
      if (!leap) CHECK(one.max_root_accel < 0.5 + 0.3 * v_top);
      // The shared measure (core/motion_quality.h) agrees.
      // (Feet that never touch the floor, a kangaroo's carried forelimbs, are not contacts.)
      std::vector<int> touching;
      for (int j : kFeet) {
        double lowest = 1e9;
        for (int t = 0; t < c.frames; ++t) lowest = std::min(lowest, c.joint(t, j).y);
        if (lowest < 0.01) touching.push_back(j);
      }
      const MotionQuality q = measureMotionQuality(c, touching);
      CHECK(q.max_penetration_m < 0.01);
      CHECK(q.max_bone_std_m < 1e-4);
      CHECK(q.max_contact_slide_m < 0.01);
      all_contact_slide = std::max(all_contact_slide, q.max_contact_slide_m);
      m.max_slide_m = std::max(m.max_slide_m, one.max_slide_m);
      m.min_y_m = std::min(m.min_y_m, one.min_y_m);
      m.max_bone_std_m = std::max(m.max_bone_std_m, one.max_bone_std_m);
      m.max_bone_err_m = std::max(m.max_bone_err_m, one.max_bone_err_m);
      m.max_step_ratio = std::max(m.max_step_ratio, one.max_step_ratio);
      m.max_turn_err_deg = std::max(m.max_turn_err_deg, one.max_turn_err_deg);
      m.max_turn_excess = std::max(m.max_turn_excess, one.max_turn_excess);
      m.max_speed_err = std::max(m.max_speed_err, one.max_speed_err);
      ++clips;
    }
    all.max_slide_m = std::max(all.max_slide_m, m.max_slide_m);
    all.min_y_m = std::min(all.min_y_m, m.min_y_m);
    all.max_bone_std_m = std::max(all.max_bone_std_m, m.max_bone_std_m);
    all.max_bone_err_m = std::max(all.max_bone_err_m, m.max_bone_err_m);
    all.max_step_ratio = std::max(all.max_step_ratio, m.max_step_ratio);
    all.max_turn_err_deg = std::max(all.max_turn_err_deg, m.max_turn_err_deg);
    all.max_turn_excess = std::max(all.max_turn_excess, m.max_turn_excess);
    all.max_speed_err = std::max(all.max_speed_err, m.max_speed_err);
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "quadruped zoo: %d clips, %.2f ms/clip (plan+synth+checks); max foot slide %.4f m, min y "
      "%.4f m, bone std %.2e m, bone err %.2e m, step/bound %.2f, turn err %.2f deg "
      "(%.2f of allowance), speed err %.3f, motion_quality contact slide %.4f m\n",
      clips, 1000 * secs / clips, all.max_slide_m, all.min_y_m, all.max_bone_std_m,
      all.max_bone_err_m, all.max_step_ratio, all.max_turn_err_deg, all.max_turn_excess,
      all.max_speed_err, all_contact_slide);
  CHECK(all.max_slide_m < 0.01);
  CHECK(all.min_y_m > -0.01);
  CHECK(all.max_bone_std_m < 1e-4);
  CHECK(all.max_bone_err_m < 1e-4);
  CHECK(all.max_step_ratio < 1.0);
  CHECK(all.max_turn_excess < 1.0);
  CHECK(all.max_speed_err < 0.2);
  CHECK(kinds.size() >= 15);
}

namespace {

ActionSpec spec(ActionKind kind, double duration_s, double speed_mps = 0, double turn_deg = 0,
                int repeats = 1) {
  ActionSpec a;
  a.kind = kind;
  a.duration_s = duration_s;
  a.speed_mps = speed_mps;
  a.turn_deg = turn_deg;
  a.repeats = repeats;
  return a;
}

MotionClip synth(const Species& s, const std::vector<ActionSpec>& plan, uint64_t seed = 7) {
  Rng rng(seed);
  return synthesizeQuadruped(s, plan, rng);
}

bool inContact(const Species& s, const MotionClip& c, int t, int joint) {
  return c.joint(t, joint).y < stanceHeight(s);
}

// Share of frames in [from, to) where two feet agree on being on the ground or not.
double contactAgreement(const Species& s, const MotionClip& c, int a, int b, int from, int to) {
  int agree = 0;
  for (int t = from; t < to; ++t) agree += inContact(s, c, t, a) == inContact(s, c, t, b);
  return static_cast<double>(agree) / (to - from);
}

}  // namespace

TEST_CASE("quadruped zoo: walking in circles turns more than 360 degrees", "[zoo][quadruped]") {
  // Species small enough to circle 400+ degrees within 8 s at walking speed without a turning
  // radius below their body length.
  for (const char* id : {"dog_labrador", "domestic_cat", "red_fox", "gray_wolf"}) {
    const Species& s = speciesById(id);
    for (double turn : {420.0, -400.0}) {
      const MotionClip c = synth(s, {spec(ActionKind::kWalk, 8.0, s.gait.walk_speed_mps, turn)});
      const std::vector<double> h = unwrappedHeading(c);
      INFO(id << " turn " << turn);
      CHECK(radToDeg(h.back() - h.front()) == Approx(turn).margin(0.1 * std::abs(turn)));
      Metrics m;
      measure(s, {spec(ActionKind::kWalk, 8.0, s.gait.walk_speed_mps, turn)}, c, m);
      CHECK(m.max_slide_m < 0.01);
      CHECK(m.max_speed_err < 0.2);
    }
  }
}

TEST_CASE("quadruped zoo: turning on the spot stays on the spot", "[zoo][quadruped]") {
  for (const char* id : {"dog_labrador", "horse", "red_kangaroo", "komodo_dragon"}) {
    const Species& s = speciesById(id);
    const MotionClip c = synth(s, {spec(ActionKind::kTurnInPlace, 4.0, 0, -150)});
    const std::vector<double> h = unwrappedHeading(c);
    INFO(id);
    CHECK(radToDeg(h.back() - h.front()) == Approx(-150).margin(15));
    const Vec3 p0 = c.joint(0, kPelvis), p1 = c.joint(c.frames - 1, kPelvis);
    // The pelvis circles the mid-trunk: it may move by about a body length, never walk away.
    CHECK(std::hypot(p1.x - p0.x, p1.z - p0.z) < 2.0 * s.hip_height_m + 0.3);
    // Feet step: every foot leaves the ground at least once.
    for (int j : kFeet) {
      bool lifted = false;
      for (int t = 0; t < c.frames; ++t) lifted |= !inContact(s, c, t, j);
      CHECK(lifted);
    }
  }
}

TEST_CASE("quadruped zoo: walking backward goes backward", "[zoo][quadruped]") {
  for (const char* id : {"dog_labrador", "horse", "cow", "brown_rat"}) {
    const Species& s = speciesById(id);
    const double v = 0.35 * s.gait.walk_speed_mps;
    const MotionClip c = synth(s, {spec(ActionKind::kWalkBackward, 3.0, v)});
    const auto f0 = c.frame(0);
    const double heading = facingHeading(f0.data());
    const Vec3 fwd = rotateY(Vec3{0, 0, 1}, heading);
    const Vec3 d = c.joint(c.frames - 1, kPelvis) - c.joint(0, kPelvis);
    INFO(id);
    CHECK(dot(d, fwd) < -0.6 * v * 3.0);
    CHECK(std::abs(radToDeg(facingHeading(c.frame(c.frames - 1).data()))) < 10);
  }
}

TEST_CASE("quadruped zoo: jumps leave the floor with all four feet", "[zoo][quadruped]") {
  for (const char* id : {"domestic_cat", "dog_labrador", "horse", "european_rabbit", "red_fox"}) {
    const Species& s = speciesById(id);
    for (double v : {0.0, 0.6 * s.gait.trot_speed_mps}) {
      const int repeats = 2;
      const MotionClip c = synth(s, {spec(ActionKind::kJump, 2 * 1.4, v, 0, repeats)});
      // Count separate airborne phases (every foot above the floor).
      int phases = 0;
      bool air_prev = false;
      for (int t = 0; t < c.frames; ++t) {
        bool air = true;
        for (int j : kFeet) air &= c.joint(t, j).y > 0.005;
        phases += air && !air_prev;
        air_prev = air;
      }
      INFO(id << " v " << v);
      CHECK(phases == repeats);
      const double dist =
          std::hypot(c.joint(c.frames - 1, kPelvis).x, c.joint(c.frames - 1, kPelvis).z);
      CHECK(dist == Approx(v * 2.8).margin(0.15 * v * 2.8 + 0.1 * s.hip_height_m));
    }
  }
}

TEST_CASE("quadruped zoo: footfalls follow the gait", "[zoo][quadruped]") {
  const int lh = kLeftFoot, rh = kRightFoot, lf = kLeftWrist, rf = kRightWrist;
  SECTION("trot: diagonal pairs move together") {
    const Species& s = speciesById("dog_labrador");
    const MotionClip c = synth(s, {spec(ActionKind::kTrot, 4.0, s.gait.trot_speed_mps)});
    CHECK(contactAgreement(s, c, lh, rf, 20, 80) > 0.8);
    CHECK(contactAgreement(s, c, rh, lf, 20, 80) > 0.8);
    CHECK(contactAgreement(s, c, lh, lf, 20, 80) < 0.6);
  }
  SECTION("pace: lateral pairs move together (camels, giraffes)") {
    for (const char* id : {"dromedary", "giraffe"}) {
      const Species& s = speciesById(id);
      const MotionClip c = synth(s, {spec(ActionKind::kTrot, 4.0, s.gait.trot_speed_mps)});
      INFO(id);
      CHECK(contactAgreement(s, c, lh, lf, 20, 80) > 0.75);
      CHECK(contactAgreement(s, c, lh, rf, 20, 80) < 0.6);
    }
  }
  SECTION("walk: at least two feet always on the ground") {
    const Species& s = speciesById("horse");
    const MotionClip c = synth(s, {spec(ActionKind::kWalk, 4.0, s.gait.walk_speed_mps)});
    for (int t = 10; t < 70; ++t) {
      int down = 0;
      for (int j : kFeet) down += inContact(s, c, t, j);
      CHECK(down >= 2);
    }
  }
  SECTION("gallop: a suspension phase with no foot down") {
    for (const char* id : {"horse", "cheetah", "dog_labrador"}) {
      const Species& s = speciesById(id);
      const double v = 0.5 * (s.gait.trot_speed_mps + s.gait.top_speed_mps);
      const MotionClip c = synth(s, {spec(ActionKind::kGallop, 3.0, v)});
      int airborne = 0;
      for (int t = 10; t < 50; ++t) {
        bool air = true;
        for (int j : kFeet) air &= !inContact(s, c, t, j);
        airborne += air;
      }
      INFO(id);
      CHECK(airborne > 0);
    }
  }
  SECTION("kangaroo hop: bipedal, hind feet together, fore feet off the ground") {
    const Species& s = speciesById("red_kangaroo");
    const MotionClip c = synth(s, {spec(ActionKind::kHop, 4.0, 0.8 * s.gait.trot_speed_mps)});
    CHECK(contactAgreement(s, c, lh, rh, 20, 60) > 0.9);
    for (int t = 20; t < 60; ++t) {
      CHECK_FALSE(inContact(s, c, t, lf));
      CHECK_FALSE(inContact(s, c, t, rf));
    }
  }
}

TEST_CASE("quadruped zoo: postures and in-place actions do what they say", "[zoo][quadruped]") {
  for (const char* id : {"dog_labrador", "domestic_cat", "horse", "cow"}) {
    const Species& s = speciesById(id);
    INFO(id);
    const auto can = quadrupedActionsFor(s);
    auto can_do = [&can](ActionKind k) { return std::count(can.begin(), can.end(), k) == 1; };
    const MotionClip stand = synth(s, {spec(ActionKind::kStandStill, 2.0)});
    const double pelvis0 = stand.joint(0, kPelvis).y;
    const double withers0 = stand.joint(0, kSpine3).y;
    if (can_do(ActionKind::kSit)) {
      const MotionClip sit =
          synth(s, {spec(ActionKind::kSit, 3.0), spec(ActionKind::kStandUp, 2.0)});
      CHECK(sit.joint(55, kPelvis).y < 0.6 * pelvis0);    // haunches down
      CHECK(sit.joint(55, kSpine3).y > 0.75 * withers0);  // front up
      CHECK(sit.joint(sit.frames - 1, kPelvis).y == Approx(pelvis0).margin(0.1 * pelvis0));
    }
    const MotionClip lie = synth(s, {spec(ActionKind::kLieDown, 3.0)});
    CHECK(lie.joint(55, kPelvis).y < 0.6 * pelvis0);
    CHECK(lie.joint(55, kSpine3).y < 0.7 * withers0);
    // Lying keeps the back roughly level (within 20 degrees).
    const Vec3 back = lie.joint(55, kSpine3) - lie.joint(55, kPelvis);
    CHECK(std::abs(radToDeg(std::atan2(back.y, std::hypot(back.x, back.z)))) < 20);
    const MotionClip rear = synth(s, {spec(ActionKind::kRearUp, 3.0)});
    CHECK(rear.joint(30, kSpine3).y > 1.2 * withers0);
    CHECK(rear.joint(30, kLeftWrist).y > 0.1 * s.hip_height_m);
    // Grazing (offered to herbivores) and sniffing bring the head down near the ground.
    const bool grazer = can_do(ActionKind::kGraze);
    const MotionClip low = synth(s, {spec(grazer ? ActionKind::kGraze : ActionKind::kSniff, 4.0)});
    double head_min = 1e9;
    for (int t = 0; t < low.frames; ++t) head_min = std::min(head_min, low.joint(t, kHead).y);
    CHECK(head_min < (grazer ? 0.35 : 0.5) * withers0);
    const MotionClip look = synth(s, {spec(ActionKind::kLookAround, 3.0)});
    double yaw_min = 0, yaw_max = 0;
    for (int t = 0; t < look.frames; ++t) {
      const Vec3 d = look.joint(t, kHead) - look.joint(t, kNeck);
      const double yaw = radToDeg(std::atan2(d.x, d.z));
      yaw_min = std::min(yaw_min, yaw);
      yaw_max = std::max(yaw_max, yaw);
    }
    CHECK(yaw_max - yaw_min > 40);
    const MotionClip shake = synth(s, {spec(ActionKind::kShake, 2.0)});
    double roll_max = 0;
    for (int t = 0; t < shake.frames; ++t) {
      const Vec3 d = shake.joint(t, kLeftCollar) - shake.joint(t, kRightCollar);
      roll_max = std::max(roll_max, std::abs(radToDeg(std::atan2(d.y, std::hypot(d.x, d.z)))));
    }
    CHECK(roll_max > 10);
  }
}

TEST_CASE("quadruped zoo: same seed, same floats", "[zoo][quadruped]") {
  const Species& s = speciesById("red_fox");
  for (uint64_t seed : {1u, 2u, 3u}) {
    Rng a = Rng::forStream(seed, 0), b = Rng::forStream(seed, 0);
    const auto plan_a = planQuadrupedActions(s, a);
    const auto plan_b = planQuadrupedActions(s, b);
    REQUIRE(plan_a.size() == plan_b.size());
    const MotionClip ca = synthesizeQuadruped(s, plan_a, a);
    const MotionClip cb = synthesizeQuadruped(s, plan_b, b);
    CHECK(ca.xyz == cb.xyz);
  }
}

TEST_CASE("quadruped zoo: plans respect posture, species abilities and the clip length",
          "[zoo][quadruped]") {
  std::map<ActionKind, int> seen;
  for (const Species& s : quadrupeds()) {
    const std::vector<ActionKind> can = quadrupedActionsFor(s);
    auto has = [&can](ActionKind k) { return std::find(can.begin(), can.end(), k) != can.end(); };
    INFO(s.id);
    if (!s.gait.can_jump) CHECK_FALSE(has(ActionKind::kJump));
    if (!s.gait.can_jump) CHECK_FALSE(has(ActionKind::kPounce));
    if (has(ActionKind::kGallop)) CHECK(s.hasGait("gallop"));
    if (s.family == "elephantid") {  // walk and amble only (gait_facts §8)
      CHECK_FALSE(has(ActionKind::kTrot));
      CHECK_FALSE(has(ActionKind::kCanter));
      CHECK_FALSE(has(ActionKind::kGallop));
    }
    for (uint64_t seed = 0; seed < 60; ++seed) {
      Rng rng = Rng::forStream(seed, 0);
      const auto plan = planQuadrupedActions(s, rng);
      REQUIRE(!plan.empty());
      REQUIRE(plan.size() <= 3);
      double total = 0;
      bool down = false;  // sitting or lying
      for (const ActionSpec& a : plan) {
        seen[a.kind]++;
        total += a.duration_s;
        CHECK(has(a.kind));
        if (a.kind == ActionKind::kStandUp) CHECK(down);
        if (down) {
          CHECK((a.kind == ActionKind::kLookAround || a.kind == ActionKind::kStandStill ||
                 a.kind == ActionKind::kStandUp));
        }
        if (a.kind == ActionKind::kSit || a.kind == ActionKind::kLieDown) down = true;
        if (a.kind == ActionKind::kStandUp) down = false;
        if (isLocomotion(a.kind)) {
          CHECK(a.speed_mps > 0);
          CHECK(a.speed_mps <= std::max(s.gait.top_speed_mps, 1.3 * s.gait.walk_speed_mps));
        } else if (a.kind != ActionKind::kJump && a.kind != ActionKind::kPounce) {
          CHECK(a.speed_mps == 0);
        }
        if (a.kind != ActionKind::kTurnInPlace && !isLocomotion(a.kind)) CHECK(a.turn_deg == 0);
      }
      CHECK(total >= 2.0 - 1e-9);
      CHECK(total <= 10.0 + 1e-9);
    }
  }
  CHECK(seen.size() >= 15);
  const Species& rabbit = speciesById("european_rabbit");
  const auto rabbit_can = quadrupedActionsFor(rabbit);
  CHECK(std::count(rabbit_can.begin(), rabbit_can.end(), ActionKind::kHop) == 1);
  const auto kangaroo_can = quadrupedActionsFor(speciesById("red_kangaroo"));
  CHECK(std::count(kangaroo_can.begin(), kangaroo_can.end(), ActionKind::kHop) == 1);
  CHECK(quadrupedActionsFor(speciesById("dog_labrador")).size() >= 15);
}

TEST_CASE("quadruped zoo: pace words give ordered speeds", "[zoo][quadruped]") {
  const Species& s = speciesById("horse");
  std::map<Pace, std::vector<double>> by_pace;
  for (uint64_t seed = 0; seed < 300; ++seed) {
    Rng rng = Rng::forStream(seed, 0);
    for (const ActionSpec& a : planQuadrupedActions(s, rng))
      if (a.kind == ActionKind::kTrot) by_pace[a.pace].push_back(a.speed_mps);
  }
  REQUIRE(!by_pace[Pace::kSlow].empty());
  REQUIRE(!by_pace[Pace::kFast].empty());
  CHECK(*std::max_element(by_pace[Pace::kSlow].begin(), by_pace[Pace::kSlow].end()) <=
        *std::min_element(by_pace[Pace::kNormal].begin(), by_pace[Pace::kNormal].end()));
  CHECK(*std::max_element(by_pace[Pace::kNormal].begin(), by_pace[Pace::kNormal].end()) <=
        *std::min_element(by_pace[Pace::kFast].begin(), by_pace[Pace::kFast].end()));
}

