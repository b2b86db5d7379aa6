// Whole-body moves that use the feet without walking: jumps (crouch, take-off, ballistic flight,
// landing), jumping jacks, front kicks and step-touch dance steps. Each lays out its event times
// once, then both its foot contacts and its body controls read the same times, so the body and
// the feet always agree (the pelvis parabola in flight is the one the feet ride on).
#include <algorithm>
#include <cmath>

#include "core/zoo_biped_internal.h"

namespace xmogen::biped {

namespace {

int kickFoot(const ActionSpec& s) { return s.side == Side::kLeft ? kLeft : kRight; }

// How much the ankle rises when the heel lifts to `pitch` (< 0) about the toe.
double heelRise(const Dims& d, double pitch) {
  return -footDirection(d, 0, pitch).y * d.foot_m - d.ankle_height_m;
}

constexpr double kTakeoffPitch = -0.7, kLandPitch = -0.35;

Contact contactAt(const Dims& d, int foot, const RootTrack& root, double t, double extra_width) {
  const RootSample r = root.at(t);
  Contact c = standingContact(d, foot, {r.x, 0, r.z}, r.heading);
  const double sx = foot == kLeft ? 1.0 : -1.0;
  c.ankle += rotateY({sx * 0.5 * extra_width, 0, 0}, r.heading);
  c.t_on = t;
  return c;
}

// Closes the open contact of a foot at t_off with a roll onto the toes, and a swing style.
void liftOff(Contact* c, double t_off, double pitch_off, double roll_s, Swing style, double lift,
             double apex) {
  c->t_off = std::max(t_off, c->t_on + 0.08);
  c->pitch_off = pitch_off;
  c->roll_off_s = roll_s;
  c->swing_after = style;
  c->lift_m = lift;
  c->apex_m = apex;
}

}  // namespace

bool isMoveAction(ActionKind k) {
  return k == ActionKind::kJump || k == ActionKind::kJumpingJacks || k == ActionKind::kKick ||
         k == ActionKind::kDance;
}

void planMoveTimes(const Dims& d, ActionSlot* a) {
  const double rs = std::sqrt(d.size);
  const int n = std::max(1, a->spec.repeats);
  const double avail = a->t1 - 0.1 - a->t_start;
  a->events.clear();
  switch (a->spec.kind) {
    case ActionKind::kJump: {
      double crouch = 0.45 * rs, recover = 0.4 * rs;
      double apex = (0.2 + 0.1 * a->var[1]) * d.size;
      if (a->spec.speed_mps > 0) apex *= 0.85;
      double flight = 2.0 * std::sqrt(2.0 * apex / kGravityMps2);
      // Squeeze the crouch and recovery, then the flight, to fit `repeats` jumps in the slot.
      const double per = avail / n;
      if (crouch + flight + recover > per) {
        const double f = std::max(0.55, (per - flight) / (crouch + recover));
        crouch *= f;
        recover *= f;
        flight = std::clamp(per - crouch - recover, 0.2, flight);
        apex = kGravityMps2 * flight * flight / 8.0;
      }
      const double cycle = crouch + flight + recover;
      const double start = a->t_start + std::max(0.0, avail - n * cycle) * 0.3;
      for (int r = 0; r < n; ++r) {
        const double c0 = start + r * cycle;
        a->events.insert(a->events.end(), {c0, c0 + crouch, c0 + crouch + flight, c0 + cycle});
      }
      a->apex_m = apex;
      // Mean ground speed over the slot equals speed_mps: the distance is covered in the flights.
      a->distance_m = std::max(0.0, a->spec.speed_mps) * (a->t1 - a->t0) / n;
      break;
    }
    case ActionKind::kJumpingJacks: {
      const double period = std::clamp((avail - 0.3) / n, 0.6 * rs, 1.4 * rs);
      const double flight = std::min(0.2 * rs, 0.3 * period);
      const double start = a->t_start + 0.2;
      for (int r = 0; r < n; ++r) {
        const double o = start + r * period;
        a->events.insert(a->events.end(),
                         {o, o + flight, o + 0.5 * period, o + 0.5 * period + flight});
      }
      a->apex_m = kGravityMps2 * flight * flight / 8.0;
      a->width_m = 0.55 * d.leg_m;
      break;
    }
    case ActionKind::kKick: {
      const double prep = 0.4 * rs, gap = 0.3 * rs;
      const double kick = std::clamp((avail - prep - 0.35) / n - gap, 0.45 * rs, 0.85 * rs);
      for (int r = 0; r < n; ++r) {
        const double lo = a->t_start + prep + r * (kick + gap);
        a->events.insert(a->events.end(), {lo, lo + kick});
      }
      break;
    }
    case ActionKind::kDance: {
      const double beat = (0.42 + 0.16 * a->var[2]) * rs;
      int beats = static_cast<int>((avail - 0.5) / beat);
      beats = std::max(2, beats - beats % 2);
      for (int k = 0; k < beats; ++k) a->events.push_back(a->t_start + 0.2 + k * beat);
      a->width_m = (0.22 + 0.12 * a->var[3]) * d.leg_m;
      a->beat_s = beat;
      break;
    }
    default:
      break;
  }
}

void moveRootMotion(const ActionSlot& a, double t, double* v_fwd, double* heading) {
  *v_fwd = 0;
  *heading = a.heading_in;
  if (a.spec.kind != ActionKind::kJump) return;
  const int n = static_cast<int>(a.events.size() / 4);
  const double turn = degToRad(a.spec.turn_deg);
  for (int r = 0; r < n; ++r) {
    const double to = a.events[4 * r + 1], ld = a.events[4 * r + 2];
    if (t >= ld) {
      *heading = a.heading_in + turn * (r + 1) / n;
      continue;
    }
    if (t >= to) {
      const double u = (t - to) / (ld - to);
      *v_fwd = a.distance_m / (ld - to);
      *heading = a.heading_in + turn * (r + smoothstep(u)) / n;
    }
    break;
  }
}

double addMoveContacts(const FootWork& w, const ActionSlot& a) {
  const Dims& d = *w.d;
  auto& lists = *w.contacts;
  const double rs = std::sqrt(d.size);
  switch (a.spec.kind) {
    case ActionKind::kJump: {
      const int n = static_cast<int>(a.events.size() / 4);
      for (int r = 0; r < n; ++r) {
        const double c0 = a.events[4 * r], to = a.events[4 * r + 1], ld = a.events[4 * r + 2];
        for (int f = 0; f < 2; ++f) {
          liftOff(&lists[f].back(), to, kTakeoffPitch, std::min(0.2, 0.6 * (to - c0)), Swing::kTuck,
                  0.1 * d.leg_m, a.apex_m);
          Contact c = contactAt(d, f, *w.root, ld, 0);
          c.pitch_on = kLandPitch;
          c.roll_on_s = 0.12 * rs;
          lists[f].push_back(c);
        }
      }
      return a.events.empty() ? a.t_start : a.events[a.events.size() - 2] + 0.15;
    }
    case ActionKind::kJumpingJacks: {
      const int n = static_cast<int>(a.events.size() / 4);
      for (int r = 0; r < n; ++r) {
        for (int half = 0; half < 2; ++half) {
          const double to = a.events[4 * r + 2 * half], ld = a.events[4 * r + 2 * half + 1];
          for (int f = 0; f < 2; ++f) {
            liftOff(&lists[f].back(), to, -0.4, 0.08, Swing::kTuck, 0.03 * d.leg_m, a.apex_m);
            Contact c = contactAt(d, f, *w.root, ld, half == 0 ? a.width_m : 0.0);
            if (half == 0) c.yaw += (f == kLeft ? 0.25 : -0.25);  // toes out when landing wide
            c.pitch_on = -0.3;
            c.roll_on_s = 0.08;
            lists[f].push_back(c);
          }
        }
      }
      return a.events.empty() ? a.t_start : a.events.back() + 0.1;
    }
    case ActionKind::kKick: {
      const int f = kickFoot(a.spec);
      for (size_t k = 0; k + 1 < a.events.size(); k += 2) {
        Contact back = lists[f].back();  // lands where it left
        liftOff(&lists[f].back(), a.events[k], 0, 0, Swing::kKick, 0, 0);
        back.t_on = a.events[k + 1];
        back.t_off = kInf;
        back.pitch_on = back.pitch_off = 0;
        back.roll_on_s = back.roll_off_s = 0;
        lists[f].push_back(back);
      }
      return a.events.empty() ? a.t_start : a.events.back() + 0.05;
    }
    case ActionKind::kDance: {
      const double beat = a.beat_s;
      for (size_t k = 0; k < a.events.size(); ++k) {
        const int f = (k / 2) % 2 == 0 ? kLeft : kRight;
        const bool out = k % 2 == 0;
        const double lo = a.events[k], td = lo + 0.6 * beat;
        Contact c = contactAt(d, f, *w.root, td, out ? 2.0 * a.width_m : 0.0);
        pushContact(&lists[f], c, 0.6 * beat, Swing::kStep, std::max(0.07 * d.leg_m, 0.035));
      }
      return a.events.empty() ? a.t_start : a.events.back() + 0.6 * beat + 0.05;
    }
    default:
      return a.t_start;
  }
}

Controls moveControls(const Dims& d, const ActionSlot& a, double t) {
  Controls c = neutralControls(d, Posture::kStanding);
  const double stand = d.stand_pelvis_y_m;
  switch (a.spec.kind) {
    case ActionKind::kJump: {
      const int n = static_cast<int>(a.events.size() / 4);
      if (n == 0) return c;
      const double dip = 0.2 * d.leg_m;
      const double y_to = stand + 0.85 * heelRise(d, kTakeoffPitch);
      const double y_ld = stand + 0.85 * heelRise(d, kLandPitch);
      int r = 0;
      while (r + 1 < n && t >= a.events[4 * (r + 1)]) ++r;
      const double c0 = a.events[4 * r], to = a.events[4 * r + 1], ld = a.events[4 * r + 2],
                   re = a.events[4 * r + 3];
      double y, pitch, swing;
      if (t < to) {
        // Counter-movement: sink with the arms back, then drive up with the arms forward.
        const double kt[4] = {c0, c0 + 0.45 * (to - c0), c0 + 0.65 * (to - c0), to};
        const double ky[4] = {stand, stand - 0.8 * dip, stand - dip, y_to};
        const double kp[4] = {0.04, 0.4, 0.5, 0.12};
        const double ks[4] = {0.05, -0.6, -0.3, 1.0};
        y = keyframes(kt, ky, 4, t);
        pitch = keyframes(kt, kp, 4, t);
        // A squeezed crouch (many jumps in a short slot) swings the arms less.
        swing = keyframes(kt, ks, 4, t) * std::min(1.0, (to - c0) / (0.45 * std::sqrt(d.size)));
      } else if (t < ld) {
        const double u = (t - to) / (ld - to);
        y = lerpD(y_to, y_ld, u) + 4.0 * u * (1.0 - u) * a.apex_m;
        pitch = lerpD(0.12, 0.25, u);
        swing =
            lerpD(1.0, 0.9, smoothstep(u)) * std::min(1.0, (to - c0) / (0.45 * std::sqrt(d.size)));
      } else {
        // Landing: absorb, then stand up again.
        const double kt[3] = {ld, ld + 0.4 * (re - ld), re};
        const double ky[3] = {y_ld, stand - 0.7 * dip, stand};
        const double kp[3] = {0.25, 0.45, 0.04};
        const double ks[3] = {0.9, 0.7, 0.05};
        y = keyframes(kt, ky, 3, t);
        pitch = keyframes(kt, kp, 3, t);
        swing = keyframes(kt, ks, 3, t);
      }
      c.pelvis_offset.y = y;
      c.spine_pitch = pitch;
      c.pelvis_pitch = 0.4 * (pitch - 0.04);
      c.head_pitch = -0.7 * (pitch + c.pelvis_pitch);
      for (int s = 0; s < 2; ++s) armFromAngles(d, s, swing, 0.15, 0.3, &c);
      return c;
    }
    case ActionKind::kJumpingJacks: {
      const int n = static_cast<int>(a.events.size() / 4);
      const double y_to = stand + 0.6 * heelRise(d, -0.4), y_ld = stand + 0.6 * heelRise(d, -0.3);
      const double dip = 0.04 * d.leg_m;
      double y = stand, open = 0;
      for (int r = 0; r < n; ++r) {
        for (int half = 0; half < 2; ++half) {
          const double to = a.events[4 * r + 2 * half], ld = a.events[4 * r + 2 * half + 1];
          if (half == 0) {
            // Arms sweep up and down once per jack, widest in the middle of the wide stance.
            const double period = a.events[4 * r + 2] - to + (a.events[4 * r + 2] - to);
            const double ph = (t - to + 0.2 * period) / period;
            if (ph > 0 && ph < 1) open = 0.5 - 0.5 * std::cos(2 * kPi * ph);
          }
          if (t >= to - 0.12 && t < to) {
            const double v = (t - to + 0.12) / 0.12;  // dip, then rise onto the toes
            y = stand - dip * bump(v) + (y_to - stand) * smoothstep(v);
          } else if (t >= to && t < ld) {
            const double u = (t - to) / (ld - to);
            y = lerpD(y_to, y_ld, u) + 4.0 * u * (1.0 - u) * a.apex_m;
          } else if (t >= ld && t < ld + 0.2) {
            const double v = (t - ld) / 0.2;  // absorb the landing
            y = y_ld + (stand - y_ld) * smoothstep(v) - dip * bump(v);
          }
        }
      }
      c.pelvis_offset.y = y;
      const double abduct = lerpD(0.12, 2.85, open);
      for (int s = 0; s < 2; ++s) armFromAngles(d, s, 0.1, abduct, 0.15 + 0.2 * bump(open), &c);
      c.head_pitch = -0.05 * open;
      return c;
    }
    case ActionKind::kKick: {
      if (a.events.empty()) return c;
      const int f = kickFoot(a.spec);
      const double sx_support = f == kLeft ? -1.0 : 1.0;
      const double first = a.events.front(), last = a.events.back();
      const double rs = std::sqrt(d.size);
      const double env = smoothstep((t - (first - 0.4 * rs)) / (0.35 * rs)) *
                         smoothstep((last + 0.4 * rs - t) / (0.35 * rs));
      c.pelvis_offset.x = sx_support * 0.75 * std::abs(d.hip_offset[kLeft].x) * env;
      c.pelvis_offset.y = d.stand_pelvis_y_m - 0.02 * d.leg_m * env;
      c.pelvis_lean = -sx_support * 0.04 * env;
      double back_lean = 0;
      for (size_t k = 0; k + 1 < a.events.size(); k += 2) {
        const double u = (t - a.events[k]) / (a.events[k + 1] - a.events[k]);
        if (u > 0 && u < 1) back_lean = 0.25 * bump(std::clamp((u - 0.2) / 0.6, 0.0, 1.0));
      }
      c.spine_pitch = 0.04 - back_lean;
      c.pelvis_pitch = -0.5 * back_lean;
      Controls guard = c;
      for (int s = 0; s < 2; ++s) {
        armToward(d, s,
                  {-0.45 * std::abs(d.shoulder_in_chest[kLeft].x), -0.05 * d.arm_m, 0.35 * d.arm_m},
                  {0.5, -1, -0.2}, &guard);
      }
      for (int s = 0; s < 2; ++s) {
        c.wrist[s] = lerp(c.wrist[s], guard.wrist[s], env);
        c.elbow[s] = lerp(c.elbow[s], guard.elbow[s], env);
      }
      return c;
    }
    case ActionKind::kDance: {
      if (a.events.empty()) return c;
      const double beat = a.beat_s;
      const double t_begin = a.events.front(), t_end = a.events.back() + beat;
      const double env = smoothstep((t - t_begin + 0.2) / 0.4) * smoothstep((t_end - t) / 0.4);
      const double ph = (t - t_begin) / beat;  // beats since the first step
      // Weight follows the stepping foot out and back (pattern L out, L in, R out, R in).
      const int k =
          std::clamp(static_cast<int>(std::floor(ph)), 0, static_cast<int>(a.events.size()) - 1);
      const double sx = (k / 2) % 2 == 0 ? 1.0 : -1.0;
      const double frac = std::clamp(ph - k, 0.0, 1.0);
      const double out_w = k % 2 == 0 ? smoothstep(frac / 0.6) : 1.0 - smoothstep(frac / 0.6);
      c.pelvis_offset.x = sx * 0.5 * a.width_m * out_w * env;
      c.pelvis_offset.y = d.stand_pelvis_y_m -
                          0.04 * d.leg_m * (0.5 - 0.5 * std::cos(2 * kPi * ph)) * env -
                          0.01 * d.leg_m * env;
      const double sway = std::sin(kPi * ph);
      c.pelvis_lean = 0.1 * sway * env;
      c.spine_lean = -0.14 * sway * env;
      c.spine_yaw = 0.12 * std::sin(kPi * ph + 0.5) * env;
      c.head_pitch = 0.06 * std::sin(2 * kPi * ph) * env;
      for (int s = 0; s < 2; ++s) {
        const double alt = s == kLeft ? sway : -sway;
        armFromAngles(d, s, lerpD(0.04, 0.6 + 0.5 * alt, env), lerpD(0.1, 0.35, env),
                      lerpD(0.2, 1.5, env), &c);
      }
      return c;
    }
    default:
      return c;
  }
}

}  // namespace xmogen::biped
