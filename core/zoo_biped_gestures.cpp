// Gestures done on the spot, layered on the neutral pose of the current posture (standing,
// seated, lying): wave, clap, punch, raise arms, bow, squat, crouch, stretch, shake out the arms,
// look around, stand still. Each starts and ends in that neutral pose, so the cross-fade with the
// neighbouring actions never has to hide a jump.
#include <algorithm>
#include <cmath>

#include "core/zoo_biped_internal.h"

namespace xmogen::biped {

namespace {

// Envelope that rises over `in_s` after t0 and falls over `out_s` before t1.
double envelope(double t, double t0, double t1, double in_s, double out_s) {
  return smoothstep((t - t0) / in_s) * smoothstep((t1 - t) / out_s);
}

void blendArm(Controls* c, const Controls& target, int s, double w) {
  c->wrist[s] = lerp(c->wrist[s], target.wrist[s], w);
  c->elbow[s] = lerp(c->elbow[s], target.elbow[s], w);
}

// Arms hanging straight down under gravity whatever the trunk does.
void hangingArms(const Dims& d, double trunk_pitch, Controls* c) {
  for (int s = 0; s < 2; ++s) armFromAngles(d, s, trunk_pitch * 0.95, 0.08, 0.15, c);
}

double shoulderX(const Dims& d) { return std::abs(d.shoulder_in_chest[kLeft].x); }

}  // namespace

Controls gestureControls(const Dims& d, const ActionSlot& a, double t) {
  const Posture posture = a.posture_in;
  Controls c = neutralControls(d, posture);
  const double t0 = a.t_start, t1 = a.t1;
  const double dur = std::max(t1 - t0, 0.5);
  const double u = std::clamp((t - t0) / dur, 0.0, 1.0);
  const int reps = std::max(1, a.spec.repeats);
  const double arm = d.arm_m;
  const double sh_x = shoulderX(d);
  const bool lying = posture == Posture::kLying;
  const bool standing = posture == Posture::kStanding;
  switch (a.spec.kind) {
    case ActionKind::kWave: {
      const double raise = std::min(0.5, 0.25 * dur);
      const double env = envelope(t, t0, t1, raise, raise);
      const double active = dur - 2 * raise;
      const double ph = std::clamp((t - t0 - raise) / active, 0.0, 1.0) * reps;
      const double swing = std::sin(2 * kPi * ph);  // one side-to-side swing per repeat
      Controls up = c;
      for (int s = 0; s < 2; ++s) {
        const bool waving =
            a.spec.side == Side::kBoth || (s == kLeft) == (a.spec.side == Side::kLeft);
        if (!waving) continue;
        // Hand above the head, forearm up, swinging side to side from the elbow. Lying on the
        // back, "up" is the chest's forward direction.
        const Vec3 rel = lying ? Vec3{(0.25 + 0.14 * swing) * arm, 0.1 * arm, 0.8 * arm}
                               : Vec3{(0.28 + 0.14 * swing) * arm, 0.76 * arm, 0.18 * arm};
        armToward(d, s, rel, lying ? Vec3{1, -0.3, -0.5} : Vec3{1, -0.6, -0.2}, &up);
        blendArm(&c, up, s, env);
      }
      c.head_lean = 0.05 * env * (a.spec.side == Side::kRight ? -1 : 1);
      break;
    }
    case ActionKind::kClap: {
      const double ready = std::min(0.35, 0.2 * dur);
      const double env = envelope(t, t0, t1, ready, ready);
      const double ph = std::clamp((t - t0 - ready) / (dur - 2 * ready), 0.0, 1.0) * reps;
      // Hands meet on the midline once per repeat (in the middle of each repeat), and are
      // apart at the start and the end.
      const double open = 0.5 + 0.5 * std::cos(2 * kPi * ph);
      const double half_gap = 0.02 * d.size + 0.16 * arm * std::sqrt(open);
      Controls clap = c;
      for (int s = 0; s < 2; ++s) {
        const Vec3 rel = lying ? Vec3{-sh_x + half_gap, -0.05 * arm, 0.7 * arm}
                               : Vec3{-sh_x + half_gap, -0.2 * arm, 0.55 * arm};
        armToward(d, s, rel, {1, -1, -0.3}, &clap);
        blendArm(&c, clap, s, env);
      }
      break;
    }
    case ActionKind::kPunch: {
      const double ready = std::min(0.35, 0.15 * dur);
      const double env = envelope(t, t0, t1, ready, ready);
      const double active = dur - 2 * ready;
      const double ph = std::clamp((t - t0 - ready) / active, 0.0, 1.0) * reps;
      const int k = std::min(static_cast<int>(ph), reps - 1);
      const double frac = std::clamp(ph - k, 0.0, 1.0);
      int hand = a.spec.side == Side::kLeft ? kLeft : kRight;
      if (a.spec.side == Side::kBoth) hand = (k % 2 == 0) ? kLeft : kRight;
      // Fast extension (25% of the cycle), short hold, slower retraction.
      const double kt[4] = {0.0, 0.25, 0.35, 0.85};
      const double kv[4] = {0.0, 1.0, 1.0, 0.0};
      const double ext = keyframes(kt, kv, 4, frac) * (active > 0 ? 1.0 : 0.0);
      Controls fight = c;
      fight.pelvis_offset.y -= 0.03 * d.leg_m;
      fight.spine_pitch = 0.1;
      for (int s = 0; s < 2; ++s) {
        const double e = s == hand ? ext : 0.0;
        const Vec3 guard{-0.5 * sh_x, 0.0, 0.32 * arm};
        const Vec3 hit{-0.6 * sh_x, 0.05 * arm, 0.96 * arm};
        armToward(d, s, lerp(guard, hit, e), {0.6, -1, -0.1}, &fight);
      }
      // The trunk turns into the punch: a right punch swings the right shoulder forward.
      fight.spine_yaw = (hand == kRight ? 0.35 : -0.35) * ext;
      fight.pelvis_yaw = 0.3 * fight.spine_yaw;
      fight.head_yaw = -fight.spine_yaw - fight.pelvis_yaw;
      c = blend(c, fight, env);
      break;
    }
    case ActionKind::kRaiseArms: {
      const double kt[4] = {0.0, 0.3, 0.7, 1.0};
      const double kv[4] = {0.0, 1.0, 1.0, 0.0};
      const double up = keyframes(kt, kv, 4, u);
      const bool forward = a.var[4] < 0.5;  // up the front or up the sides
      for (int s = 0; s < 2; ++s) {
        if (forward) {
          armFromAngles(d, s, lerpD(0.04, 2.95, up), 0.12, 0.2 * (1 - up), &c);
        } else {
          armFromAngles(d, s, 0.1 + 0.1 * up, lerpD(0.1, 2.95, up), 0.2 * (1 - up), &c);
        }
      }
      c.head_pitch -= 0.2 * up;
      c.spine_pitch -= 0.05 * up;
      break;
    }
    case ActionKind::kBow: {
      const double kt[4] = {0.0, 0.35, 0.65, 1.0};
      const double kv[4] = {0.0, 1.0, 1.0, 0.0};
      const double b = keyframes(kt, kv, 4, u);
      const double depth = (0.75 + 0.35 * a.var[4]) * b;
      c.spine_pitch = 0.04 + 0.75 * depth;
      c.pelvis_pitch = 0.25 * depth;
      c.pelvis_offset.z = -0.07 * d.leg_m * depth;  // hips back to keep the weight over the feet
      c.head_pitch = 0.15 * depth;
      hangingArms(d, c.spine_pitch + c.pelvis_pitch, &c);
      break;
    }
    case ActionKind::kSquat:
    case ActionKind::kCrouch: {
      const bool squat = a.spec.kind == ActionKind::kSquat;
      double b;
      if (squat) {
        // One smooth down-and-up per repeat, a short pause standing between repeats.
        const double ph = u * reps;
        const double frac = ph - std::floor(ph);
        b = ph >= reps ? 0.0 : bump(std::clamp(frac / 0.9, 0.0, 1.0));
      } else {
        const double kt[4] = {0.0, 0.3, 0.7, 1.0};
        const double kv[4] = {0.0, 1.0, 1.0, 0.0};
        b = keyframes(kt, kv, 4, u);
      }
      const double depth = (squat ? 0.38 + 0.08 * a.var[4] : 0.48 + 0.06 * a.var[4]) * d.leg_m;
      c.pelvis_offset.y = d.stand_pelvis_y_m - depth * b;
      c.pelvis_offset.z = -0.2 * d.leg_m * b;
      c.pelvis_pitch = 0.3 * b;
      c.spine_pitch = 0.04 + (squat ? 0.35 : 0.5) * b;
      c.head_pitch = -0.45 * b;
      for (int s = 0; s < 2; ++s) {
        if (squat) {
          armFromAngles(d, s, lerpD(0.04, 1.45, b), 0.1, 0.2, &c);  // arms forward for balance
        } else {
          armFromAngles(d, s, lerpD(0.04, 0.75, b), 0.15, lerpD(0.2, 0.9, b), &c);
        }
      }
      break;
    }
    case ActionKind::kStretch: {
      // Arms up, bend left, bend right, open the arms wide, then back to neutral.
      const double kt[7] = {0.0, 0.18, 0.36, 0.56, 0.74, 0.88, 1.0};
      const double k_up[7] = {0.0, 1.0, 1.0, 1.0, 0.55, 0.4, 0.0};
      const double k_lean[7] = {0.0, 0.0, 0.3, -0.3, 0.0, 0.0, 0.0};
      const double k_open[7] = {0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0};
      const double up = keyframes(kt, k_up, 7, u), open = keyframes(kt, k_open, 7, u);
      const double lean = keyframes(kt, k_lean, 7, u) * (0.8 + 0.4 * a.var[4]);
      c.spine_lean = lean;
      c.pelvis_offset.x = -0.15 * lean * d.leg_m;
      c.spine_pitch = 0.04 - 0.12 * open;
      c.head_pitch -= 0.15 * up;
      for (int s = 0; s < 2; ++s) {
        const double abduct = std::max(lerpD(0.1, 2.95, up), lerpD(0.1, 1.55, open));
        armFromAngles(d, s, 0.15 * (1 - open), abduct, 0.15, &c);
      }
      break;
    }
    case ActionKind::kShake: {
      const double env = envelope(t, t0, t1, 0.3, 0.3);
      const double f_hz = 4.0 + 1.5 * a.var[4];
      for (int s = 0; s < 2; ++s) {
        const double ph = 2 * kPi * f_hz * (t - t0) + (s == kLeft ? 0.0 : 1.7 + a.var[5]);
        armFromAngles(d, s, 0.15 + 0.12 * std::sin(ph) * env, 0.25 + 0.1 * std::sin(ph * 0.5) * env,
                      0.35 + 0.3 * std::sin(ph + 1.0) * env, &c);
      }
      if (standing)
        c.pelvis_offset.y -=
            0.012 * d.leg_m * (0.5 - 0.5 * std::cos(2 * kPi * 2.2 * (t - t0))) * env;
      c.head_lean = 0.05 * std::sin(2 * kPi * 1.3 * (t - t0)) * env;
      break;
    }
    case ActionKind::kLookAround: {
      // Three glances drawn per action: e.g. left, right, back to the centre.
      const double first = (a.var[4] < 0.5 ? 1.0 : -1.0) * (0.7 + 0.5 * a.var[5]);
      const double second = -first / std::abs(first) * (0.7 + 0.5 * a.var[6]);
      const double kt[6] = {0.0, 0.25, 0.4, 0.65, 0.8, 1.0};
      const double ky[6] = {0.0, first, first, second, second, 0.0};
      const double kp[6] = {0.0, -0.1, -0.1, 0.15 * (a.var[7] - 0.5), 0.0, 0.0};
      const double yaw = keyframes(kt, ky, 6, u), pitch = keyframes(kt, kp, 6, u);
      const double trunk = lying ? 0.0 : (standing ? 0.35 : 0.25);
      c.spine_yaw += trunk * yaw;
      c.head_yaw += (1 - trunk) * yaw;
      c.head_pitch += pitch;
      break;
    }
    case ActionKind::kStandStill:
    default: {
      // Breathing and, standing, a slow weight shift from foot to foot.
      const double tt = t - t0;
      const double breath = std::sin(2 * kPi * tt / (3.2 + a.var[4]));
      c.spine_pitch += 0.015 * breath;
      c.head_yaw +=
          0.12 * std::sin(2 * kPi * tt / 5.5 + 6.0 * a.var[5]) * envelope(t, t0, t1, 0.5, 0.5);
      if (standing) {
        const double shift = std::sin(2 * kPi * tt / (3.5 + 2 * a.var[6]) + kPi * a.var[7]);
        const double env = envelope(t, t0, t1, 0.6, 0.6);
        c.pelvis_offset.x += 0.025 * d.size * shift * env;
        c.pelvis_lean -= 0.03 * shift * env;
        c.spine_lean += 0.035 * shift * env;
      }
      break;
    }
  }
  return c;
}

}  // namespace xmogen::biped
