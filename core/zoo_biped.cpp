// synthesizeBiped: lays the plan on the timeline, integrates the root, lets every action place
// the feet, then builds each frame from root + cross-faded controls + feet (see the overview in
// zoo_biped_internal.h). Randomness: eight uniforms per action from the caller's Rng, drawn in
// plan order before anything else, so the same seed gives the same floats.
#include "core/zoo_biped.h"

#include <algorithm>
#include <cmath>

#include "core/zoo_biped_internal.h"

namespace xmogen {

namespace {

using namespace biped;

constexpr int kBlendFrames = 8;  // 0.4 s cross-fade between consecutive actions

// Heading profile over an action: turn rate 1 - (1-2u)^n, zero at both ends (no angular-velocity
// jumps at the boundaries), flat in the middle for large n. Normalised to S(1) = 1.
double turnProfile(double u, int n) {
  u = std::clamp(u, 0.0, 1.0);
  const double s = u + (std::pow(1.0 - 2.0 * u, n + 1) - 1.0) / (2.0 * (n + 1));
  return s * (n + 1) / n;
}

// Time to reach / leave a speed from / to a standstill (about 5-6 m/s^2 at a sprint).
double rampSeconds(double speed_mps) { return std::clamp(0.35 + 0.1 * speed_mps, 0.4, 1.0); }

// Quadruped-only kinds, if a plan ever carries them, become the nearest human action, and
// out-of-range numbers are clamped, so any spec gives a sane clip.
ActionSpec asHuman(ActionSpec a) {
  switch (a.kind) {
    case ActionKind::kCanter:
      a.kind = ActionKind::kRun;
      break;
    case ActionKind::kGraze:
    case ActionKind::kSniff:
    case ActionKind::kPlayBow:
      a.kind = ActionKind::kBow;
      break;
    case ActionKind::kPounce:
      a.kind = ActionKind::kJump;
      break;
    case ActionKind::kRearUp:
      a.kind = ActionKind::kRaiseArms;
      break;
    case ActionKind::kCount:
      a.kind = ActionKind::kStandStill;
      break;
    default:
      break;
  }
  if (!std::isfinite(a.speed_mps) || a.speed_mps < 0) a.speed_mps = 0;
  if (!std::isfinite(a.turn_deg)) a.turn_deg = 0;
  if (!std::isfinite(a.duration_s) || a.duration_s < kDt_s) a.duration_s = kDt_s;
  a.duration_s = std::min(a.duration_s, 60.0);
  a.repeats = std::clamp(a.repeats, 1, 12);
  if (isLocomotion(a.kind) && a.speed_mps < 0.05) a.speed_mps = 0.05;
  return a;
}

bool appliesTurn(const ActionSlot& s) { return s.stepping || s.spec.kind == ActionKind::kJump; }

bool usesFeet(ActionKind k) {
  return isMoveAction(k) || isPostureAction(k) || k == ActionKind::kSquat ||
         k == ActionKind::kCrouch || k == ActionKind::kBow;
}

// Root motion of a stepping segment slots[i..j].
struct SegmentMotion {
  const std::vector<ActionSlot>* slots;
  int i, j;
  bool from_start, to_end;

  // Cruise velocity of slots[k] at time t (a back-and-forth sidestep reverses half way).
  void cruise(int k, double t, double* vf, double* vs) const {
    const ActionSlot& a = (*slots)[k];
    cruiseVelocity(a.motion_spec, vf, vs);
    if (a.spec.kind == ActionKind::kSidestep && a.spec.side == Side::kBoth) {
      const double u = (t - a.t0) / (a.t1 - a.t0);
      *vs *= 1.0 - 2.0 * smoothstep((u - 0.38) / 0.24);
    }
  }
  void cruiseAtEnd(int k, double* vf, double* vs) const { cruise(k, (*slots)[k].t1, vf, vs); }
  void cruiseAtStart(int k, double* vf, double* vs) const { cruise(k, (*slots)[k].t0, vf, vs); }
  // Speed change from slots[k] to slots[k+1], spread over a window centred on their boundary:
  // about 3 m/s^2, as a person speeding up from a walk into a sprint over a few strides.
  double betweenRamp(int k) const {
    double af, as, bf, bs;
    cruiseAtEnd(k, &af, &as);
    cruiseAtStart(k + 1, &bf, &bs);
    const auto& s = *slots;
    const double room = 0.8 * std::min(s[k].t1 - s[k].t0, s[k + 1].t1 - s[k + 1].t0);
    return std::min(std::clamp(std::hypot(bf - af, bs - as) / 4.0, 0.5, 1.6), room);
  }
  // Fraction of that window inside slots[k]: the faster action takes most of the change, so a
  // walk before a sprint stays a walk (and keeps its mean speed).
  double share(int k) const {
    double af, as, bf, bs;
    cruiseAtEnd(k, &af, &as);
    cruiseAtStart(k + 1, &bf, &bs);
    const double a = std::hypot(af, as), b = std::hypot(bf, bs);
    return std::clamp(a / std::max(a + b, 1e-6), 0.15, 0.85);
  }

  void operator()(double t, double* v_fwd, double* v_side, double* heading) const {
    const auto& s = *slots;
    int k = i;
    while (k < j && t >= s[k].t1) ++k;
    const ActionSlot& a = s[k];
    // Heading.
    double ws = k == i ? a.t_start : a.t0, we = a.t1;
    int n = 6;
    if (a.spec.kind == ActionKind::kTurnInPlace) {
      // Turn on the spot: bell-shaped rate, finishing early so the last step can square up.
      n = 2;
      ws += 0.1;
      we = std::max(ws + 0.5, we - 0.35);
    }
    *heading = a.heading_in + degToRad(a.spec.turn_deg) * turnProfile((t - ws) / (we - ws), n);
    // Velocity, with ramps from/to standing at the segment ends and between actions.
    double vf, vs;
    cruise(k, t, &vf, &vs);
    if (k > i && t < a.t0 + (1.0 - share(k - 1)) * betweenRamp(k - 1)) {
      double pf, ps;
      cruiseAtEnd(k - 1, &pf, &ps);
      const double r = betweenRamp(k - 1);
      const double w = smoothstep((t - (a.t0 - share(k - 1) * r)) / r);
      vf = lerpD(pf, vf, w);
      vs = lerpD(ps, vs, w);
    } else if (k < j && t >= a.t1 - share(k) * betweenRamp(k)) {
      double nf, ns;
      cruiseAtStart(k + 1, &nf, &ns);
      const double r = betweenRamp(k);
      const double w = smoothstep((t - (a.t1 - share(k) * r)) / r);
      vf = lerpD(vf, nf, w);
      vs = lerpD(vs, ns, w);
    }
    double scale = 1;
    if (k == i && !from_start) {
      scale *= smoothstep((t - a.t_start) / rampSeconds(std::hypot(vf, vs)));
    }
    if (k == j && !to_end) {
      scale *= smoothstep((a.t1 - t) / rampSeconds(std::hypot(vf, vs)));
    }
    *v_fwd = vf * scale;
    *v_side = vs * scale;
  }
};

Controls rawControls(const Dims& d, const ActionSlot& a, const BipedGait& g, const RootSample& root,
                     const std::array<FootFrame, 2>& feet, double t) {
  if (a.stepping) return locomotionControls(d, a, g, root, feet, t);
  if (isMoveAction(a.spec.kind)) return moveControls(d, a, t);
  if (isPostureAction(a.spec.kind)) return postureControls(d, a, t);
  return gestureControls(d, a, t);
}

}  // namespace

double bipedMaxJointStep_m(const Species& species) {
  const double leg = species.bones[kLeftKnee - 1] + species.bones[kLeftAnkle - 1];
  return std::max(3.2 * species.gait.top_speed_mps, 14.0 * leg) / kFps;
}

MotionClip synthesizeBiped(const Species& species, const std::vector<ActionSpec>& plan_in,
                           Rng& rng) {
  std::vector<ActionSpec> plan = plan_in;
  if (plan.empty()) {
    ActionSpec idle;
    idle.kind = ActionKind::kStandStill;
    idle.duration_s = 2.0;
    plan.push_back(idle);
  }
  const Dims d = makeDims(species);
  const int n = static_cast<int>(plan.size());

  // 1. Timeline, postures, headings and per-action random variations.
  std::vector<ActionSlot> slots(n);
  int frame = 0;
  Posture posture = Posture::kStanding;
  double heading = 0;
  for (int i = 0; i < n; ++i) {
    ActionSlot& s = slots[i];
    s.spec = s.motion_spec = asHuman(plan[i]);
    s.f0 = frame;
    s.f1 = frame + std::max(1, static_cast<int>(std::lround(s.spec.duration_s * kFps)));
    frame = s.f1;
    s.t0 = s.f0 * kDt_s;
    s.t1 = s.f1 * kDt_s;
    s.t_start = s.t0;
    for (double& v : s.var) v = rng.uniform();
    s.stepping = isLocomotion(s.spec.kind) || s.spec.kind == ActionKind::kTurnInPlace;
    s.posture_in = posture;
    if (s.spec.kind == ActionKind::kSit) posture = Posture::kSeated;  // from lying: sits up
    if (s.spec.kind == ActionKind::kLieDown) posture = Posture::kLying;
    if (s.spec.kind == ActionKind::kStandUp) posture = Posture::kStanding;
    s.posture_out = posture;
    s.heading_in = heading;
    if (appliesTurn(s)) heading += degToRad(s.spec.turn_deg);
  }
  const int total_frames = frame;
  const double clip_s = total_frames * kDt_s;

  // 2-3. Root track and foot contacts, action by action (a stepping segment at once).
  RootTrack root;
  root.reset(-3.0, clip_s + 3.0);
  std::array<std::vector<Contact>, 2> contacts;
  // Clips start mid-stride when they start with locomotion, except a hop: a one-legged hop
  // starts from standing so the free foot is seen on the floor before it lifts.
  const bool mid_stride_start = slots[0].stepping && slots[0].spec.kind != ActionKind::kHop;
  if (!mid_stride_start) {
    for (int f = 0; f < 2; ++f) contacts[f].push_back(standingContact(d, f, {0, 0, 0}, 0));
  }
  std::vector<BipedGait> gaits(n);
  double feet_free = 0;
  for (int i = 0; i < n;) {
    if (slots[i].stepping) {
      int j = i;
      while (j + 1 < n && slots[j + 1].stepping) ++j;
      const bool from_start = i == 0 && mid_stride_start, to_end = j == n - 1;
      slots[i].t_start =
          from_start ? 0.0 : std::min(std::max(slots[i].t0, feet_free), slots[i].t0 + 0.6);
      // Speed up the cruise so that the mean over each action still equals speed_mps despite
      // accelerating from / braking to a standstill inside it.
      // The cruise speeds are found by a few fixed-point rounds on the actual speed profile.
      const SegmentMotion motion{&slots, i, j, from_start, to_end};
      for (int round = 0; round < 3; ++round) {
        for (int k = i; k <= j; ++k) {
          ActionSlot& s = slots[k];
          if (s.spec.speed_mps <= 0) continue;
          double sum = 0;
          int count = 0;
          for (double t = s.t0 + 0.0125; t < s.t1; t += 0.025, ++count) {
            double vf, vs, h;
            motion(t, &vf, &vs, &h);
            sum += std::hypot(vf, vs);
          }
          const double mean = sum / std::max(count, 1);
          // Never faster than the build's top speed, whatever the ramps cost.
          const double max_scale = std::max(1.0, d.top_mps / s.spec.speed_mps);
          if (mean > 1e-6) {
            s.cruise_scale =
                std::clamp(s.cruise_scale * s.spec.speed_mps / mean, 0.7, std::min(1.5, max_scale));
          }
          s.motion_spec.speed_mps = s.spec.speed_mps * s.cruise_scale;
        }
      }
      for (int k = i; k <= j; ++k) gaits[k] = gaitFor(d, slots[k].motion_spec);
      root.integrate(from_start ? root.beginTime() : slots[i].t0,
                     to_end ? clip_s + 3.0 : slots[j].t1, motion);
      feet_free = scheduleSteps(d, root, slots, i, j, from_start, to_end, clip_s, &contacts);
      i = j + 1;
    } else {
      ActionSlot& s = slots[i];
      if (usesFeet(s.spec.kind)) {
        s.t_start = std::min(std::max(s.t0, feet_free), s.t0 + 0.4 * (s.t1 - s.t0));
      }
      if (isMoveAction(s.spec.kind)) planMoveTimes(d, &s);
      root.integrate(s.t0, s.t1, [&s](double t, double* vf, double* vs, double* h) {
        *vs = 0;
        moveRootMotion(s, t, vf, h);
      });
      if (isMoveAction(s.spec.kind)) {
        feet_free = std::max(feet_free, addMoveContacts({&d, &root, &contacts}, s));
      }
      ++i;
    }
  }

  // 4-5. Frames: feet, cross-faded controls, pose.
  MotionClip clip(total_frames);
  Pose pose;
  size_t cursor[2] = {0, 0};
  int k = 0;
  for (int f = 0; f < total_frames; ++f) {
    const double t = f * kDt_s;
    while (k + 1 < n && f >= slots[k].f1) ++k;
    const RootSample r = root.at(t);
    std::array<FootFrame, 2> feet;
    for (int s = 0; s < 2; ++s) feet[s] = evalFoot(d, contacts[s], root, s, t, &cursor[s]);
    Controls c = rawControls(d, slots[k], gaits[k], r, feet, t);
    const double half = kBlendFrames / 2.0;
    if (k > 0 && f < slots[k].f0 + half) {
      const double w = smoothstep((f - (slots[k].f0 - half) + 0.5) / kBlendFrames);
      c = blend(rawControls(d, slots[k - 1], gaits[k - 1], r, feet, t), c, w);
    } else if (k + 1 < n && f >= slots[k].f1 - half) {
      const double w = smoothstep((f - (slots[k].f1 - half) + 0.5) / kBlendFrames);
      c = blend(c, rawControls(d, slots[k + 1], gaits[k + 1], r, feet, t), w);
    }
    solvePose(d, r, c, feet, &pose);
    clip.setFrame(f, pose);
  }

  // Frame 0: pelvis over the origin, facing +Z (a rigid motion, so nothing else changes).
  const auto first = clip.frame(0);
  const Vec3 origin{first[kPelvis].x, 0, first[kPelvis].z};
  const double h0 = facingHeading(first.data());
  for (int f = 0; f < total_frames; ++f) {
    for (int j = 0; j < kNumJoints; ++j) {
      clip.setJoint(f, j, rotateY(clip.joint(f, j) - origin, -h0));
    }
  }
  return clip;
}

}  // namespace xmogen
