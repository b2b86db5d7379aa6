// What each quadruped action does to the body over its own time. Every action returns body
// parameters (offsets from standing) and a forward ground speed; feet are not decided here: the
// foot planner (zoo_quadruped_synth.cpp) plants and swings them from the nominal footholds these
// parameters imply. Overlays fade in and out at the action's ends so that chained actions blend.
#include <algorithm>
#include <cmath>

#include "core/zoo_quadruped_internal.h"

namespace xmogen::quad {

namespace {

constexpr double kTwoPi = 2 * kPi;

// 0 at the ends of [0, d], 1 inside, with smooth ramps of `ramp` seconds.
double envelope(double t, double d, double ramp) {
  ramp = std::min(ramp, 0.5 * d);
  if (ramp <= 0) return 1;
  return smoothstep(t / ramp) * smoothstep((d - t) / ramp);
}

void lerpParams(BodyParams& out, const BodyParams& a, const BodyParams& b, double w) {
  for (int i = 0; i < kNumParams; ++i) out[i] = a[i] + (b[i] - a[i]) * w;
}

// Phase-locked trunk, head and tail motion of a gait (gait_facts §5, §6, §12.5-6).
void gaitOverlay(const QuadBody& body, const ActionInstance& a, double t, double env,
                 BodyParams& p) {
  const Gait& g = a.gait;
  const double phi = a.phase0 + g.freq_hz * t;
  const double hind_mid = 0.5 * (g.offset[kLH] + g.offset[kRH]) + 0.5 * g.duty[kLH];
  const double fore_mid = 0.5 * (g.offset[kLF] + g.offset[kRF]) + 0.5 * g.duty[kLF];
  const double n = g.bounces_per_stride;
  const double c = std::cos(kTwoPi * n * (phi - hind_mid));
  // Walks vault (trunk highest at midstance); trots, gallops and bounds compress at midstance.
  // The crouch is held for the whole action (a clip may start mid-stride); blends with the
  // neighbouring actions ease it in and out.
  p[kPelvisDy] += env * g.bounce_m * (g.vaulting ? c : -c) - g.crouch_m;
  // Head: lowest during fore stance; 2 nods per stride at walk/trot, 1 pitch cycle at gallop.
  const double nod = g.vaulting ? 0.06 : (n == 2 ? 0.03 : 0.07);
  p[kNeckPitch] -= env * nod * std::cos(kTwoPi * n * (phi - fore_mid));
  switch (g.kind) {
    case GaitKind::kCanter:
    case GaitKind::kGallopTransverse:
    case GaitKind::kGallopRotary:
    case GaitKind::kHalfBound:
    case GaitKind::kBound: {
      // Rocking: the trunk pitches and the spine flexes and extends once per stride.
      const double s = std::sin(kTwoPi * (phi - hind_mid));
      const bool flexy = g.kind != GaitKind::kGallopTransverse && g.kind != GaitKind::kCanter;
      // (Rocking moves the withers by at most 2% of h: a long trunk rocks less.)
      const double rock = std::min(0.035, 0.02 * body.hip_height_m / (0.5 * body.trunk_m));
      p[kPitch] += env * rock * s;
      p[kFlex] += env * (flexy ? 0.1 : 0.04) * std::cos(kTwoPi * (phi - hind_mid));
      p[kPelvisDy] -= env * 0.04 * body.hip_height_m;
      p[kNeckPitch] -= env * 0.2;
      p[kHeadPitch] += env * 0.15;
      p[kTailLift] += env * 0.25;
      break;
    }
    case GaitKind::kBipedalHop:
      // The trunk comes up from the nose-down four-footed stance to about level.
      p[kPitch] +=
          env * (std::max(0.0, -body.pitch0_rad) + 0.05 * std::sin(kTwoPi * (phi - hind_mid)));
      p[kTailLift] += env * (0.35 + 0.1 * std::cos(kTwoPi * (phi - hind_mid)));
      break;
    case GaitKind::kTrot:
    case GaitKind::kPace:
      p[kNeckPitch] -= env * 0.08;
      p[kRoll] += env * (g.kind == GaitKind::kPace ? 0.05 : 0.01) * std::sin(kTwoPi * phi);
      break;
    default:
      p[kRoll] += env * 0.02 * std::sin(kTwoPi * phi);
      break;
  }
  // Sprawlers undulate the spine laterally in time with the diagonal pair (§8).
  if (body.sprawler) p[kBend] += env * 0.15 * std::sin(kTwoPi * phi);
  p[kTailYaw] += env * 0.12 * std::sin(kTwoPi * phi + a.var[0]);
  // Carry the fore limbs during a bipedal hop.
  // (for the whole action: blends with the neighbours lift and set them down at the boundary)
  if (g.fore_carried) p[kCarry2] = p[kCarry3] = 1.0;
}

// Piecewise smooth interpolation through keys spaced evenly in (0, d), starting and ending at 0.
double keyed(double t, double d, const double* keys, int n) {
  const double seg = d / (n + 1);
  const int i = std::clamp(static_cast<int>(t / seg), 0, n);
  const double from = i == 0 ? 0.0 : keys[i - 1];
  const double to = i == n ? 0.0 : keys[i];
  return from + (to - from) * smootherstep(t / seg - i);
}

struct JumpTiming {
  double cycle_s, flight_s, takeoff_s, land_s, height_m, ramp_s, flight_speed_mps, land_swing_s;
};

JumpTiming jumpTiming(const QuadBody& body, const ActionInstance& a, double d) {
  JumpTiming j;
  const int n = std::max(1, a.spec.repeats);
  j.cycle_s = d / n;
  j.height_m = std::max(0.1, (a.spec.speed_mps > 0 ? 0.3 : 0.35) * body.hip_height_m);
  j.flight_s = std::min(2.0 * std::sqrt(2.0 * j.height_m / kGravityMps2), 0.6 * j.cycle_s);
  const double ground = j.cycle_s - j.flight_s;
  j.takeoff_s = 0.55 * ground;
  j.land_s = j.takeoff_s + j.flight_s;
  j.ramp_s = std::min(0.08, 0.25 * j.flight_s);
  j.land_swing_s = std::min(0.12, 0.3 * j.flight_s);
  const double dist = std::max(0.0, a.spec.speed_mps) * j.cycle_s;
  j.flight_speed_mps = dist / (j.flight_s - j.ramp_s);
  return j;
}

void jumpAction(const QuadBody& body, const ActionInstance& a, double t, double d, BodyParams& p,
                double* speed) {
  const JumpTiming j = jumpTiming(body, a, d);
  const int n = std::max(1, a.spec.repeats);
  const int i = std::clamp(static_cast<int>(t / j.cycle_s), 0, n - 1);
  const double s = t - i * j.cycle_s;
  const double crouch_m = 0.15 * body.pelvis_y_m;
  if (s < j.takeoff_s) {
    const double u = s / j.takeoff_s;
    p[kPelvisDy] -= crouch_m * std::sin(kPi * u);
    p[kPitch] -= 0.08 * std::sin(kPi * u);
    p[kNeckPitch] -= 0.15 * std::sin(kPi * u);
  } else if (s < j.land_s) {
    const double u = (s - j.takeoff_s) / j.flight_s;
    p[kPelvisDy] += 4 * j.height_m * u * (1 - u);
    p[kPitch] += 0.15 * (1 - 2 * u);
    p[kTailLift] += 0.3 * std::sin(kPi * u);
  } else {
    const double u = (s - j.land_s) / (j.cycle_s - j.land_s);
    p[kPelvisDy] -= 0.8 * crouch_m * std::sin(kPi * u);
    p[kNeckPitch] -= 0.1 * std::sin(kPi * u);
  }
  // Horizontal speed only while airborne (feet planted on the ground do not slide).
  const double w = smoothstep((s - j.takeoff_s) / j.ramp_s) * smoothstep((j.land_s - s) / j.ramp_s);
  *speed = j.flight_speed_mps * w;
  // The feet start to lift a frame before the body leaves (fore first), so that no foot is
  // dragged off the floor by a rising hip.
  const bool hind_air = s >= j.takeoff_s - 0.06 && s < j.land_s - j.land_swing_s;
  const bool fore_air = s >= j.takeoff_s - 0.1 && s < j.land_s - j.land_swing_s - 0.04;
  p[kCarry0] = p[kCarry1] = hind_air ? 1 : 0;
  p[kCarry2] = p[kCarry3] = fore_air ? 1 : 0;
}

void pounceAction(const QuadBody& body, const ActionInstance& a, double t, double d, BodyParams& p,
                  double* speed) {
  const double crouch_end = 0.4 * d;
  const double height = std::max(0.1, 0.3 * body.hip_height_m);
  const double flight = std::min(2.0 * std::sqrt(2.0 * height / kGravityMps2), 0.35 * d);
  const double land = crouch_end + flight;
  const double ramp = std::min(0.08, 0.25 * flight);
  const double dist = a.spec.speed_mps > 0 ? a.spec.speed_mps * d : 1.5 * body.trunk_m;
  const double v_air = dist / (flight - ramp);
  const double crouch_w = smoothstep(t / (0.6 * crouch_end)) * (t < crouch_end ? 1.0 : 0.0);
  // Stalking crouch: low, head forward and down, tail twitching.
  p[kPelvisDy] -= 0.18 * body.pelvis_y_m * crouch_w;
  p[kPitch] -= 0.06 * crouch_w;
  p[kNeckPitch] -= 0.3 * crouch_w;
  p[kHeadPitch] += 0.2 * crouch_w;
  p[kTailYaw] += 0.3 * crouch_w * std::sin(kTwoPi * 2.5 * t);
  if (t >= crouch_end && t < land) {
    const double u = (t - crouch_end) / flight;
    p[kPelvisDy] += 4 * height * u * (1 - u);
    p[kPitch] += 0.2 - 0.5 * u;  // nose dives onto the front paws
    p[kNeckPitch] -= 0.2;
    p[kTailLift] += 0.4;
  } else if (t >= land) {
    // Pinning the prey: front low, head down, then recovering.
    const double u = std::min(1.0, (t - land) / std::max(0.3, d - land));
    const double w = std::sin(kPi * std::min(1.0, u * 1.3 + 0.0));
    p[kHeadDown] = 0.6 * w;
    p[kPitch] -= 0.12 * w;
  }
  const double w = smoothstep((t - crouch_end) / ramp) * smoothstep((land - t) / ramp);
  *speed = v_air * w;
  const double swing = std::min(0.12, 0.3 * flight);
  const bool fore_air = t >= crouch_end - 0.1 && t < land - swing - 0.06;  // front lands first
  const bool hind_air = t >= crouch_end - 0.06 && t < land - swing + 0.02;
  p[kCarry0] = p[kCarry1] = hind_air ? 1 : 0;
  p[kCarry2] = p[kCarry3] = fore_air ? 1 : 0;
}

}  // namespace

BodyParams postureParams(const QuadBody& body, Posture posture) {
  if (posture == Posture::kSit) return body.sit;
  if (posture == Posture::kLie) return body.lie;
  BodyParams p{};
  p.fill(0);
  return p;
}

void evalAction(const QuadBody& body, const ActionInstance& a, double t, BodyParams* out,
                double* speed_out) {
  const double d = std::max(kDt, a.num_frames * kDt);
  t = std::clamp(t, 0.0, d);
  BodyParams& p = *out;
  double speed = 0;
  // Posture: held, or changed over the action's first part (sit, lie down, stand up).
  if (a.from == a.to) {
    p = postureParams(body, a.from);
  } else {
    // The feet move to their new places first (the planner steps them), then the body folds or
    // rises: lowering the hips over feet that have not stepped yet would fold the legs into
    // the floor.
    // Standing up is the other way round: the body rises part way on the folded legs first,
    // then the feet step back under it.
    const double trans = std::min(a.to == Posture::kLie ? 1.6 : 1.2, 0.6 * d);
    const double delay = std::min(0.35, 0.1 * d);
    const BodyParams from = postureParams(body, a.from), to = postureParams(body, a.to);
    const bool rising = a.to == Posture::kStand;
    lerpParams(p, from, to, smootherstep((t - (rising ? 0.0 : delay)) / trans));
    const double w_feet = rising ? smootherstep((t - 0.3 * trans) / (0.6 * trans))
                                 : smootherstep(t / (0.5 * trans + delay));
    // Lying down, the fore feet go forward once the chest is on its way down (they cannot
    // reach that far ahead of a standing shoulder).
    const double w_fore =
        a.to == Posture::kLie ? smootherstep((t - delay - 0.2 * trans) / (0.5 * trans)) : w_feet;
    for (int i : {kFootDz0, kFootDz1, kFootSpread}) p[i] = from[i] + (to[i] - from[i]) * w_feet;
    for (int i : {kFootDz2, kFootDz3}) p[i] = from[i] + (to[i] - from[i]) * w_fore;
  }
  const double env = envelope(t, d, 0.5);
  const double turn_rad = degToRad(a.spec.turn_deg);
  const double h = body.hip_height_m;
  const double* var = a.var.data();
  switch (a.spec.kind) {
    case ActionKind::kWalk:
    case ActionKind::kTrot:
    case ActionKind::kCanter:
    case ActionKind::kGallop:
    case ActionKind::kRun:
    case ActionKind::kHop:
    case ActionKind::kWalkBackward: {
      const bool back = a.spec.kind == ActionKind::kWalkBackward;
      speed = back ? -std::abs(a.spec.speed_mps) : a.spec.speed_mps;
      gaitOverlay(body, a, t, envelope(t, d, 0.3), p);
      // Lean the spine and look into a curve.
      const double yaw_rate = turn_rad / d;
      p[kBend] += env * std::clamp(0.3 * yaw_rate, -0.3, 0.3);
      p[kNeckYaw] += env * std::clamp(0.25 * yaw_rate, -0.35, 0.35);
      if (back) {
        p[kNeckPitch] -= 0.1 * env;
        p[kHeadPitch] -= 0.1 * env;
      }
      break;
    }
    case ActionKind::kSniff: {
      speed = a.creep_mps;
      gaitOverlay(body, a, t, env, p);
      p[kHeadDown] = 0.95 * envelope(t, d, 0.6);
      p[kPitch] += 0.8 * body.graze_pitch_rad * envelope(t, d, 0.6);
      p[kPelvisDy] -= 0.04 * h * env;
      p[kNeckYaw] += env * 0.3 * std::sin(kTwoPi * 0.45 * t + var[1]);
      p[kHeadPitch] += env * 0.04 * std::sin(kTwoPi * 5.0 * t);
      p[kTailLift] += 0.15 * env;
      break;
    }
    case ActionKind::kGraze: {
      const double down = envelope(t, d, 0.7);
      p[kHeadDown] = down;
      p[kPitch] += (body.graze_pitch_rad - 0.03) * down;
      p[kHeadPitch] += down * 0.06 * std::sin(kTwoPi * 1.6 * t);  // cropping and chewing
      p[kNeckYaw] += down * 0.25 * std::sin(kTwoPi * 0.2 * t + var[1]);
      p[kTailYaw] += 0.35 * std::sin(kTwoPi * 0.4 * t + var[0]);
      // One fore foot forward, as grazers stand staggered.
      p[var[2] > 0 ? kFootDz2 : kFootDz3] += 0.22 * body.fore_leg_m * down;
      break;
    }
    case ActionKind::kLookAround: {
      const int n = var[3] > 0 ? 3 : 2;
      double yaw_keys[3], pitch_keys[3];
      const double sign = var[2] > 0 ? 1.0 : -1.0;
      for (int k = 0; k < n; ++k) {
        // Head turns of 35-57 degrees each way, slower than ~3 rad/s at the peak of a swing.
        const double seg = d / (n + 1);
        const double amp = std::min(0.6 + 0.4 * std::abs(var[4 + k]), 3.0 * seg / (1.875 * 2));
        yaw_keys[k] = sign * ((k % 2) ? -1 : 1) * amp;
        pitch_keys[k] = 0.15 * var[5 + k % 2];
      }
      p[kNeckYaw] += keyed(t, d, yaw_keys, n);
      p[kHeadPitch] += keyed(t, d, pitch_keys, n);
      p[kBend] += 0.25 * keyed(t, d, yaw_keys, n);
      p[kFlex] += 0.01 * std::sin(kTwoPi * 0.3 * t);
      break;
    }
    case ActionKind::kStandStill: {
      p[kFlex] += 0.015 * std::sin(kTwoPi * 0.3 * t);  // breathing
      p[kPelvisDy] += 0.004 * h * std::sin(kTwoPi * 0.3 * t);
      p[kRoll] += env * 0.03 * std::sin(kTwoPi * 0.15 * t + var[0]);  // weight shifts
      p[kNeckYaw] += env * 0.15 * std::sin(kTwoPi * 0.12 * t + var[1]);
      p[kNeckPitch] += env * 0.05 * std::sin(kTwoPi * 0.2 * t + var[2]);
      p[kTailYaw] += 0.25 * std::sin(kTwoPi * 0.3 * t + var[3]);
      break;
    }
    case ActionKind::kShake: {
      // Wet-dog shake: the trunk rolls back and forth at ~4-5 Hz (slower for big animals), the
      // head and tail whip in counter-phase.
      // (At most 4.5 Hz: 20 fps draws a cycle with at least four frames.)
      const double f = std::clamp(4.5 * std::sqrt(0.42 / h), 2.5, 4.5);
      const double tail_len =
          body.bones[kTail1 - 1] + body.bones[kTail2 - 1] + body.bones[kTail3 - 1];
      const double tail_amp = 0.4 * std::min(1.0, 1.2 * h / std::max(tail_len, 1e-6));
      const double e = envelope(t, d, 0.35);
      const double s = std::sin(kTwoPi * f * t);
      p[kRoll] += 0.3 * e * s;
      p[kNeckYaw] -= 0.25 * e * s;
      p[kNeckPitch] -= 0.12 * e;
      p[kPelvisDy] -= 0.03 * h * e;
      p[kTailYaw] += tail_amp * e * s;  // long tails swing less far
      break;
    }
    case ActionKind::kTurnInPlace: {
      const double sign = turn_rad >= 0 ? 1.0 : -1.0;
      p[kNeckYaw] += 0.3 * sign * env;
      p[kBend] += 0.12 * sign * env;
      p[kPelvisDy] -= 0.02 * h * env;
      break;
    }
    case ActionKind::kSit:
    case ActionKind::kLieDown:
    case ActionKind::kStandUp: {
      p[kFlex] += 0.012 * std::sin(kTwoPi * 0.3 * t);
      p[kNeckYaw] += env * 0.2 * std::sin(kTwoPi * 0.15 * t + var[1]);
      p[kTailYaw] += 0.15 * std::sin(kTwoPi * 0.25 * t + var[3]);
      break;
    }
    case ActionKind::kRearUp: {
      // Rise onto the hind legs, hold, come down; the fore feet leave the ground.
      const double rise = std::min(0.8, 0.35 * d);
      const double w = smootherstep(t / rise) * smootherstep((d - t) / rise);
      const double target = degToRad(40 + 20 * std::abs(var[4]));
      const double up = std::max(0.0, target - body.pitch0_rad);
      p[kPitch] += up * w;
      p[kPelvisDy] -= 0.1 * body.pelvis_y_m * w;
      p[kNeckPitch] += (0.15 - 0.5 * up) * w;
      p[kHeadPitch] += 0.15 * w;
      p[kTailLift] -= 0.6 * up * w;
      const double carry = std::clamp((w - 0.1) / 0.2, 0.0, 1.0);
      p[kCarry2] = p[kCarry3] = carry;
      break;
    }
    case ActionKind::kPlayBow: {
      const double w = envelope(t, d, std::min(0.6, 0.3 * d));
      p[kPitch] -= 0.3 * w;
      p[kFootDz2] += 0.3 * body.fore_leg_m * w;
      p[kFootDz3] += 0.3 * body.fore_leg_m * w;
      p[kNeckPitch] += 0.35 * w;
      p[kHeadPitch] += 0.2 * w;
      p[kTailLift] += 0.5 * w;
      const double tail_len =
          body.bones[kTail1 - 1] + body.bones[kTail2 - 1] + body.bones[kTail3 - 1];
      p[kTailYaw] += 0.5 * std::min(1.0, 1.2 * h / std::max(tail_len, 1e-6)) * w *
                     std::sin(kTwoPi * 3.0 * t);  // wagging; long tails swing less far
      break;
    }
    case ActionKind::kJump:
      jumpAction(body, a, t, d, p, &speed);
      break;
    case ActionKind::kPounce:
      pounceAction(body, a, t, d, p, &speed);
      break;
    default:
      break;
  }
  *speed_out = speed;
}

}  // namespace xmogen::quad
