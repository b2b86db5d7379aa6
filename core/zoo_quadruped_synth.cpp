// The quadruped clip: lays the actions on a timeline, blends their body parameters and ground
// speeds across each boundary, integrates the root path (speed along the heading plus each
// action's exact turn), plans the feet, and builds every frame.
//
// Foot planner (zoo_quadruped_feet.cpp). A foot is always in one of five states: planted at a world
// foothold (it does not move at all), swinging between two footholds, lifting to or dropping from
// the body, or carried by the body (jumps, rearing, a kangaroo's forelimbs). Steps are triggered
//  - by the gait clock of a locomotion action: lift-off when the foot's phase passes its duty
//    factor, landing where the body will be at mid-stance (so stride length follows speed);
//  - by reach: a planted foot that the body is about to leave out of its leg's reach (checked
//    against the hip or shoulder of the next frame) steps at once;
//  - reactively when standing (turning on the spot, sitting, lying, settling after a stop):
//    the foot furthest from where the posture wants it steps, one foot at a time (or a
//    diagonal pair when turning, a hind or fore pair when the posture changes).
// Feet in the air are kept within their leg's reach, so no leg is ever pulled off its foot.
#include <algorithm>
#include <cmath>

#include "core/zoo_quadruped.h"
#include "core/zoo_quadruped_internal.h"

namespace xmogen {

using namespace quad;

namespace {

Posture postureAfter(ActionKind kind, Posture from) {
  switch (kind) {
    case ActionKind::kSit:
      return Posture::kSit;
    case ActionKind::kLieDown:
      return Posture::kLie;
    case ActionKind::kStandUp:
      return Posture::kStand;
    case ActionKind::kLookAround:
    case ActionKind::kStandStill:
      return from;
    default:
      return Posture::kStand;  // everything else is done standing
  }
}

bool isStepping(ActionKind kind) { return isLocomotion(kind) || kind == ActionKind::kSniff; }

// Per-frame turn profile of an action: a plateau with smooth ramps whose discrete sum over the
// action's frame transitions is exactly the requested turn.
void fillYaw(const ActionInstance& a, std::vector<double>& dyaw) {
  const int n = a.num_frames;
  if (n < 2 || a.spec.turn_deg == 0) return;
  const double d = (n - 1) * kDt;
  const double ramp = std::min(0.4, 0.3 * d);
  double sum = 0;
  for (int k = 1; k < n; ++k) {
    const double t = (k - 0.5) * kDt;
    sum += smoothstep(t / ramp) * smoothstep((d - t) / ramp);
  }
  const double scale = sum > 0 ? degToRad(a.spec.turn_deg) / sum : 0;
  for (int k = 1; k < n; ++k) {
    const double t = (k - 0.5) * kDt;
    dyaw[a.first_frame + k] = scale * smoothstep(t / ramp) * smoothstep((d - t) / ramp);
  }
}

}  // namespace

MotionClip synthesizeQuadruped(const Species& species, const std::vector<ActionSpec>& plan,
                               Rng& rng) {
  const QuadBody body = deriveBody(species);

  // ---- actions on the timeline ----
  std::vector<ActionInstance> acts;
  int frames = 0;
  Posture posture = Posture::kStand;
  for (const ActionSpec& spec : plan) {
    ActionInstance a;
    a.spec = spec;
    a.first_frame = frames;
    a.num_frames = std::max(1, static_cast<int>(std::lround(spec.duration_s * kFps)));
    a.from = posture;
    a.to = postureAfter(spec.kind, posture);
    a.stepping = isStepping(spec.kind);
    for (double& v : a.var) v = rng.uniform(-1.0, 1.0);
    const bool left_lead = a.var[7] > 0;
    if (spec.kind == ActionKind::kSniff) {
      a.creep_mps = 0.2 * species.gait.walk_speed_mps;
      a.gait = gaitFor(species, body, ActionKind::kWalk, a.creep_mps, left_lead);
    } else if (a.stepping) {
      a.gait = gaitFor(species, body, spec.kind, spec.speed_mps, left_lead);
    }
    a.phase0 = rng.uniform();
    posture = a.to;
    frames += a.num_frames;
    acts.push_back(a);
  }
  MotionClip clip(frames);
  if (frames == 0) return clip;
  const int n_acts = static_cast<int>(acts.size());

  // ---- blended parameters and speeds ----
  // Half-width of the blend at the boundary before action i (0.2-0.8 s: longer for big changes
  // of speed, never more than 40% of either action).
  std::vector<double> half(n_acts, 0.0);
  for (int i = 1; i < n_acts; ++i) {
    const double dv = std::abs(acts[i].spec.speed_mps - acts[i - 1].spec.speed_mps);
    const double shortest = std::min(acts[i].num_frames, acts[i - 1].num_frames) * kDt;
    half[i] = std::min(std::clamp(0.2 + 0.12 * dv, 0.2, 0.8), 0.4 * shortest);
  }
  // Centre of each blend: on the boundary, or shifted into the faster action when the speeds
  // differ a lot, so that a slow action is not eaten by the other's acceleration or braking.
  std::vector<double> centre(n_acts, 0.0);
  for (int i = 1; i < n_acts; ++i) {
    centre[i] = acts[i].first_frame * kDt;
    const double va = std::abs(acts[i - 1].spec.speed_mps), vb = std::abs(acts[i].spec.speed_mps);
    const bool loco_a = isLocomotion(acts[i - 1].spec.kind),
               loco_b = isLocomotion(acts[i].spec.kind);
    if (loco_a && loco_b && va > 2 * vb) centre[i] -= 0.9 * half[i];
    if (loco_a && loco_b && vb > 2 * va) centre[i] += 0.9 * half[i];
  }
  ClipTimeline tl;
  tl.body = &body;
  tl.frames = frames;
  tl.params.resize(frames);
  tl.speed.assign(frames, 0.0);
  tl.heading.assign(frames, 0.0);
  tl.anchor.assign(frames, Vec3{});
  std::vector<double> speed_scale(n_acts, 1.0);
  // Blend weights per frame: own action, neighbour and weight of the neighbour.
  std::vector<int> owner(frames), other(frames, -1);
  std::vector<double> other_w(frames, 0.0);
  std::vector<double> own_v(frames), other_v(frames, 0.0);
  for (int i = 0; i < n_acts; ++i) {
    const ActionInstance& a = acts[i];
    const double t0 = a.first_frame * kDt;
    for (int k = 0; k < a.num_frames; ++k) {
      const int f = a.first_frame + k;
      const double tau = f * kDt;
      owner[f] = i;
      BodyParams p;
      double v;
      evalAction(body, a, tau - t0, &p, &v);
      own_v[f] = v;
      int j = -1;
      double w = 0;
      if (i > 0 && tau < centre[i] + half[i]) {
        j = i - 1;
        w = 1.0 - smoothstep((tau - (centre[i] - half[i])) / (2 * half[i]));
      } else if (i + 1 < n_acts && tau >= centre[i + 1] - half[i + 1]) {
        j = i + 1;
        w = smoothstep((tau - (centre[i + 1] - half[i + 1])) / (2 * half[i + 1]));
      }
      if (j >= 0 && w > 0) {
        BodyParams q;
        double vq;
        evalAction(body, acts[j], tau - acts[j].first_frame * kDt, &q, &vq);
        for (int m = 0; m < kNumParams; ++m) p[m] += (q[m] - p[m]) * w;
        // A foot carried by either action is carried through the blend: it leaves the ground
        // before the body speeds up (kangaroo forelimbs) rather than being dragged.
        for (int m = kCarry0; m <= kCarry3; ++m) p[m] = std::max(p[m], q[m] * std::min(1.0, 2 * w));
        other[f] = j;
        other_w[f] = w;
        other_v[f] = vq;
      }
      tl.params[f] = p;
    }
  }
  // Locomotion keeps its requested mean speed despite the ramps of the blends (two passes).
  for (int pass = 0; pass < 3; ++pass) {
    for (int f = 0; f < frames; ++f) {
      const double vo = own_v[f] * speed_scale[owner[f]];
      const double vn = other[f] >= 0 ? other_v[f] * speed_scale[other[f]] : 0.0;
      tl.speed[f] = vo + (vn - vo) * other_w[f];
    }
    if (pass == 2) break;
    for (int i = 0; i < n_acts; ++i) {
      if (!isLocomotion(acts[i].spec.kind) || acts[i].num_frames < 2) continue;
      double sum = 0;
      for (int k = 1; k < acts[i].num_frames; ++k) {
        const int f = acts[i].first_frame + k;
        sum += 0.5 * (tl.speed[f - 1] + tl.speed[f]);
      }
      const double mean = sum / (acts[i].num_frames - 1);
      const double want = std::abs(acts[i].spec.speed_mps);
      if (std::abs(mean) > 1e-6 && want > 0)
        speed_scale[i] *= std::clamp(want / std::abs(mean), 0.8, 1.25);
    }
  }

  // ---- root path ----
  std::vector<double> dyaw(frames, 0.0);
  for (const ActionInstance& a : acts) fillYaw(a, dyaw);
  tl.anchor[0] = Vec3{0, 0, body.pivot_m - tl.params[0][kRootDz]};
  for (int f = 1; f < frames; ++f) {
    tl.heading[f] = tl.heading[f - 1] + dyaw[f];
    const double mid = 0.5 * (tl.heading[f - 1] + tl.heading[f]);
    const double step = 0.5 * (tl.speed[f - 1] + tl.speed[f]) * kDt;
    tl.anchor[f] = tl.anchor[f - 1] + rotateY(Vec3{0, 0, step}, mid);
  }
  // Lean into curves (tan(lean) = v * omega / g), capped at 7 degrees: horses lean a little
  // less than the physics says (gait_facts §11), and a rolled girdle lifts the outer leg.
  for (int f = 0; f < frames; ++f) {
    const double omega = (f > 0 ? dyaw[f] : (frames > 1 ? dyaw[1] : 0.0)) / kDt;
    tl.params[f][kRoll] += std::clamp(std::atan(tl.speed[f] * omega / kGravityMps2), -0.12, 0.12);
  }

  // ---- stepping windows: which gait clock drives the feet at each time ----
  std::vector<double> win_lo(n_acts), win_hi(n_acts);
  for (int i = 0; i < n_acts; ++i) {
    win_lo[i] = acts[i].first_frame * kDt;
    win_hi[i] = (acts[i].first_frame + acts[i].num_frames) * kDt;
    if (i > 0 && !acts[i - 1].stepping) win_lo[i] = centre[i] - half[i];
    if (i + 1 < n_acts && !acts[i + 1].stepping) win_hi[i] = centre[i + 1] + half[i + 1];
  }
  // ---- feet and frames ----
  tl.owner = std::move(owner);
  tl.win_lo = std::move(win_lo);
  tl.win_hi = std::move(win_hi);
  planFeetAndPose(body, acts, tl, &clip);
  return clip;
}

}  // namespace xmogen
