// Posture changes: sit down on the floor (knees up), lie down on the back, stand up again. The feet
// stay planted throughout: the pelvis travels back and down over them like a person lowering
// onto the floor, so nothing slides. Each transition is a chain of key poses blended in control
// space and ends exactly on the posture's neutral pose, which the following action starts from.
#include <algorithm>
#include <cmath>

#include "core/zoo_biped_internal.h"

namespace xmogen::biped {

namespace {

// Half-way down: a deep squat with the hips back, arms forward to balance.
Controls squatKey(const Dims& d) {
  Controls c = neutralControls(d, Posture::kStanding);
  c.pelvis_offset = {0, d.stand_pelvis_y_m - 0.48 * d.leg_m, -0.28 * d.leg_m};
  c.pelvis_pitch = 0.25;
  c.spine_pitch = 0.45;
  c.head_pitch = -0.4;
  for (int s = 0; s < 2; ++s) armFromAngles(d, s, 1.0, 0.15, 0.4, &c);
  return c;
}

// Just above the floor, reaching back with the hands.
Controls lowerKey(const Dims& d) {
  Controls c = neutralControls(d, Posture::kSeated);
  c.pelvis_offset = {0, d.seat_pelvis_y_m + 0.06 * d.leg_m, -0.8 * d.sit_back_m};
  c.pelvis_pitch = -0.05;
  c.spine_pitch = 0.25;
  c.head_pitch = -0.1;
  for (int s = 0; s < 2; ++s) armFromAngles(d, s, 0.5, 0.25, 0.5, &c);
  return c;
}

// Rocking forward from the floor to get the weight over the feet before standing.
Controls rockKey(const Dims& d) {
  Controls c = neutralControls(d, Posture::kSeated);
  c.pelvis_offset = {0, d.seat_pelvis_y_m + 0.08 * d.leg_m, -0.75 * d.sit_back_m};
  c.pelvis_pitch = 0.1;
  c.spine_pitch = 0.6;
  c.head_pitch = -0.4;
  for (int s = 0; s < 2; ++s) armFromAngles(d, s, 1.3, 0.15, 0.3, &c);
  return c;
}

// Half reclined, propped on the elbows.
Controls reclineKey(const Dims& d) {
  Controls c = neutralControls(d, Posture::kSeated);
  c.pelvis_offset.y = 0.5 * (d.seat_pelvis_y_m + d.lie_pelvis_y_m);
  c.pelvis_pitch = -0.75;
  c.spine_pitch = -0.1;
  c.head_pitch = 0.35;
  for (int s = 0; s < 2; ++s) armFromAngles(d, s, -0.6, 0.3, 1.2, &c);
  return c;
}

// Plays keys[0..n-1] over [t0, t1] at the given fractions.
Controls playKeys(const Controls* keys, const double* at, int n, double t0, double t1, double t) {
  const double u = std::clamp((t - t0) / std::max(t1 - t0, 1e-6), 0.0, 1.0);
  for (int i = 1; i < n; ++i) {
    if (u <= at[i]) {
      const double w = smootherstep((u - at[i - 1]) / std::max(at[i] - at[i - 1], 1e-6));
      return blend(keys[i - 1], keys[i], w);
    }
  }
  return keys[n - 1];
}

// Seated or lying idle: breathing.
Controls restAt(const Dims& d, Posture p, double t) {
  Controls c = neutralControls(d, p);
  c.spine_pitch += 0.012 * std::sin(2 * kPi * t / 3.6);
  return c;
}

}  // namespace

bool isPostureAction(ActionKind k) {
  return k == ActionKind::kSit || k == ActionKind::kLieDown || k == ActionKind::kStandUp;
}

Controls postureControls(const Dims& d, const ActionSlot& a, double t) {
  const double t0 = a.t_start + 0.1;
  const double dur = std::max(a.t1 - t0 - 0.15, 0.8);
  const double rs = std::sqrt(d.size);
  const Controls stand = neutralControls(d, Posture::kStanding);
  const Controls seated = neutralControls(d, Posture::kSeated);
  const Controls lying = neutralControls(d, Posture::kLying);
  switch (a.spec.kind) {
    case ActionKind::kSit: {
      if (a.posture_in == Posture::kSeated) return restAt(d, Posture::kSeated, t);
      if (a.posture_in == Posture::kLying) {
        // Sitting up from lying on the back.
        const double t_up = std::min(dur, 1.4 * rs);
        if (t > t0 + t_up) return restAt(d, Posture::kSeated, t - t0 - t_up);
        const Controls keys[3] = {lying, reclineKey(d), seated};
        const double at[3] = {0.0, 0.5, 1.0};
        return playKeys(keys, at, 3, t0, t0 + t_up, t);
      }
      const double t_down = std::min(dur, 2.0 * rs);
      if (t > t0 + t_down) return restAt(d, Posture::kSeated, t - t0 - t_down);
      const Controls keys[4] = {stand, squatKey(d), lowerKey(d), seated};
      const double at[4] = {0.0, 0.45, 0.8, 1.0};
      return playKeys(keys, at, 4, t0, t0 + t_down, t);
    }
    case ActionKind::kLieDown: {
      if (a.posture_in == Posture::kLying) return restAt(d, Posture::kLying, t);
      double t_sit = 0;
      if (a.posture_in == Posture::kStanding) {
        t_sit = std::min(0.55 * dur, 1.9 * rs);
        if (t <= t0 + t_sit) {
          const Controls keys[4] = {stand, squatKey(d), lowerKey(d), seated};
          const double at[4] = {0.0, 0.45, 0.8, 1.0};
          return playKeys(keys, at, 4, t0, t0 + t_sit, t);
        }
      }
      const double t_back = std::min(dur - t_sit, 1.5 * rs);
      const double tb0 = t0 + t_sit;
      if (t > tb0 + t_back) return restAt(d, Posture::kLying, t - tb0 - t_back);
      const Controls keys[3] = {seated, reclineKey(d), lying};
      const double at[3] = {0.0, 0.5, 1.0};
      return playKeys(keys, at, 3, tb0, tb0 + t_back, t);
    }
    case ActionKind::kStandUp: {
      if (a.posture_in == Posture::kStanding) return stand;
      double t_up = 0;
      if (a.posture_in == Posture::kLying) {
        t_up = std::min(0.45 * dur, 1.4 * rs);
        if (t <= t0 + t_up) {
          const Controls keys[3] = {lying, reclineKey(d), seated};
          const double at[3] = {0.0, 0.5, 1.0};
          return playKeys(keys, at, 3, t0, t0 + t_up, t);
        }
      }
      const double t_rise = std::min(dur - t_up, 2.0 * rs);
      const double tr0 = t0 + t_up;
      if (t > tr0 + t_rise) return stand;
      const Controls keys[4] = {seated, rockKey(d), squatKey(d), stand};
      const double at[4] = {0.0, 0.3, 0.65, 1.0};
      return playKeys(keys, at, 4, tr0, tr0 + t_rise, t);
    }
    default:
      return stand;
  }
}

}  // namespace xmogen::biped
