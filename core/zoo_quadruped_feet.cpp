// The quadruped foot planner: from the blended timeline (body parameters, speed, heading and
// root path per frame) it decides, frame by frame, where each of the four feet is, and builds
// the poses. The rules of stepping are summarised in zoo_quadruped_synth.cpp.
#include <algorithm>
#include <cmath>

#include "core/zoo_quadruped_internal.h"

namespace xmogen::quad {

namespace {

constexpr double kCarrySwing_s = 0.1;  // lift to / drop from the body
constexpr double kMinLift_m = 0.015;   // swing clearance even for rat-sized feet

enum class FootMode { kPlanted, kSwing, kLift, kCarried, kDrop };

struct FootState {
  FootMode mode = FootMode::kPlanted;
  Vec3 hold;              // foothold (planted) or swing start
  Vec3 to;                // swing end
  double t0 = 0, t1 = 0;  // swing times (s)
  double lift_m = 0;
  double landed_s = -1e9;
  long long last_cycle = 0;
  int cycle_owner = -1;
  bool follow = false;  // a gait swing: the foot is carried along with the body as it lifts
  bool pulled = false;  // lifted at the end of its reach: it moves with the body at once
  Vec3 body0;           // anchor at lift-off, for `follow`
};

// `anchor` is the body's anchor now. A gait swing starts out moving with the body (a foot left
// standing in the air behind a galloping body would stretch the leg out flat) and blends into
// the straight path to its landing spot.
Vec3 swingPoint(const FootState& s, double t, const Vec3& anchor) {
  const double u = std::clamp((t - s.t0) / std::max(1e-6, s.t1 - s.t0), 0.0, 1.0);
  // Lift first and set down last: no horizontal motion in the first and last 15% of the swing,
  // and a height profile that rises quickly off the floor (a foot that scuffs would slide).
  const double w = smoothstep((u - 0.15) / 0.7);
  Vec3 p = lerp(s.hold, s.to, w);
  // (The following eases in while the foot leaves the floor: a foot still touching it must not
  // be dragged.)
  // A foot lifted because the leg ran out of reach follows at once (it would be dragged).
  if (s.follow) p += (anchor - s.body0) * ((1 - w) * (s.pulled ? 1.0 : smoothstep(u / 0.25)));
  p.y += std::max(s.lift_m, kMinLift_m) * std::sqrt(std::sin(kPi * u));
  return p;
}

}  // namespace

// Nominal foothold of `foot` for the posture at time t, on the floor, in the world.
Vec3 ClipTimeline::desired(int foot, double t) const {
  const double ft = std::clamp(t / kDt, 0.0, frames - 1.0);
  const int i = std::min(static_cast<int>(ft), frames - 1);
  const int j = std::min(i + 1, frames - 1);
  const double w = ft - i;
  const BodyParams& a = params[i];
  const BodyParams& b = params[j];
  const double dz = a[kFootDz0 + foot] + (b[kFootDz0 + foot] - a[kFootDz0 + foot]) * w;
  const double spread = a[kFootSpread] + (b[kFootSpread] - a[kFootSpread]) * w;
  const Vec3 nominal = body->nominal[foot];
  const Vec3 local{nominal.x + sideSign(foot) * spread, 0, nominal.z + dz};
  const double hd = heading[i] + (heading[j] - heading[i]) * w;
  Vec3 origin = lerp(anchor[i], anchor[j], w);
  double extra = 0;
  if (t < 0) extra = speed[0] * t;
  if (t > (frames - 1) * kDt) extra = speed[frames - 1] * (t - (frames - 1) * kDt);
  origin += rotateY(Vec3{0, 0, extra}, hd);
  Vec3 p = rotateY(local, hd) + origin;
  p.y = 0;
  return p;
}

// Carried feet are tucked under the body, and always clear of the floor (a body crouched to
// leap would otherwise tuck the feet into the ground).
Vec3 ClipTimeline::carried(int foot, int frame) const {
  Vec3 p = rotateY(carriedFootLocal(*body, params[frame], foot), heading[frame]) + anchor[frame];
  p.y = std::max(p.y, std::max(0.06 * body->hip_height_m + 0.01, 0.03));
  return p;
}

void planFeetAndPose(const QuadBody& body, const std::vector<ActionInstance>& acts,
                     const ClipTimeline& tl, MotionClip* out) {
  MotionClip& clip = *out;
  const int frames = tl.frames;
  const int n_acts = static_cast<int>(acts.size());
  const double h = body.hip_height_m;
  const std::vector<int>& owner = tl.owner;
  const std::vector<double>& win_lo = tl.win_lo;
  const std::vector<double>& win_hi = tl.win_hi;
  auto stepOwner = [&](double tau, int own) {
    if (acts[own].stepping) return own;
    if (own > 0 && acts[own - 1].stepping && tau < win_hi[own - 1]) return own - 1;
    if (own + 1 < n_acts && acts[own + 1].stepping && tau >= win_lo[own + 1]) return own + 1;
    return -1;
  };
  auto cycleOf = [&](const ActionInstance& a, int foot, double tau) {
    const double phi = a.phase0 + a.gait.freq_hz * (tau - a.first_frame * kDt);
    return static_cast<long long>(std::floor(phi - a.gait.offset[foot] - a.gait.duty[foot]));
  };

  std::array<FootState, kNumFeet> feet;
  for (int f = 0; f < kNumFeet; ++f) {
    feet[f].hold = tl.desired(f, 0.0);
    feet[f].landed_s = -1.0;
  }
  // A clip that starts in a gait starts mid-stride: each foot where its phase puts it.
  if (acts[0].stepping) {
    const ActionInstance& a = acts[0];
    const Gait& g = a.gait;
    for (int f = 0; f < kNumFeet; ++f) {
      if (g.fore_carried && isFore(f)) continue;
      const double u = a.phase0 - g.offset[f] - std::floor(a.phase0 - g.offset[f]);
      const double df = g.duty[f];
      if (u < df) {
        feet[f].hold = tl.desired(f, (0.5 * df - u) / g.freq_hz);
        feet[f].landed_s = -u / g.freq_hz;
      } else {
        FootState& s = feet[f];
        s.mode = FootMode::kSwing;
        s.t0 = -(u - df) / g.freq_hz;
        s.t1 = s.t0 + (1 - df) / g.freq_hz;
        s.hold = tl.desired(f, s.t0 - 0.5 * df / g.freq_hz);
        s.to = tl.desired(f, s.t1 + 0.5 * df / g.freq_hz);
        s.lift_m = g.lift_m;
      }
    }
  }
  // Feet the first frame already carries (a clip that starts mid-hop) start in the air.
  for (int f = 0; f < kNumFeet; ++f) {
    if (tl.params[0][kCarry0 + f] >= 0.5) feet[f].mode = FootMode::kCarried;
  }
  const double reactive_swing_s = std::clamp(0.25 + 0.15 * h, 0.25, 0.55);
  const double turn_swing_s = std::clamp(0.2 + 0.1 * h, 0.2, 0.4);
  const double reach = maxStanceSweep(body);
  std::array<Vec3, kNumFeet> pos;
  double last_swing = 0;  // scapula swing of the previous frame (for the reach checks)
  Pose pose;
  for (int fr = 0; fr < frames; ++fr) {
    const double tau = fr * kDt;
    const BodyParams& p = tl.params[fr];
    const int own = owner[fr];
    // Finish swings.
    for (FootState& s : feet) {
      if ((s.mode == FootMode::kSwing || s.mode == FootMode::kDrop) && tau >= s.t1) {
        s.mode = FootMode::kPlanted;
        s.hold = s.to;
        s.landed_s = s.t1;
      } else if (s.mode == FootMode::kLift && tau >= s.t1) {
        s.mode = FootMode::kCarried;
      }
    }
    // Carrying: the body takes the foot off the ground and gives it back.
    for (int f = 0; f < kNumFeet; ++f) {
      FootState& s = feet[f];
      const bool carry = p[kCarry0 + f] >= 0.5;
      if (carry && (s.mode == FootMode::kPlanted || s.mode == FootMode::kSwing)) {
        if (s.mode == FootMode::kSwing) s.hold = swingPoint(s, tau, tl.anchor[fr]);  // cut short
        s.mode = FootMode::kLift;
        s.t0 = tau;
        s.t1 = tau + kCarrySwing_s;
      } else if (!carry && (s.mode == FootMode::kCarried || s.mode == FootMode::kLift)) {
        s.hold = s.mode == FootMode::kCarried ? tl.carried(f, fr) : pos[f];
        s.mode = FootMode::kDrop;
        s.t0 = tau;
        s.t1 = tau + kCarrySwing_s;
        s.to = tl.desired(f, s.t1);
        s.lift_m = 0;
      }
    }
    // Feet the body is about to leave out of reach must go now, whatever the clock says.
    std::array<bool, kNumFeet> overreach{};
    {
      const int nx = std::min(fr + 1, frames - 1);
      const std::array<Vec3, kNumFeet> roots = limbRoots(body, tl.params[nx], last_swing);
      for (int f = 0; f < kNumFeet; ++f) {
        const Vec3 root = rotateY(roots[f], tl.heading[nx]) + tl.anchor[nx];
        overreach[f] =
            feet[f].mode == FootMode::kPlanted && (feet[f].hold - root).norm() > legReach(body, f);
      }
    }
    const int so = stepOwner(tau, own);
    if (so >= 0) {
      const ActionInstance& a = acts[so];
      const Gait& g = a.gait;
      for (int f = 0; f < kNumFeet; ++f) {
        FootState& s = feet[f];
        if (g.fore_carried && isFore(f)) continue;
        const long long cyc = cycleOf(a, f, tau);
        if (s.cycle_owner != so) {
          s.cycle_owner = so;
          s.last_cycle = cycleOf(a, f, std::max(tau - kDt, win_lo[so]));
        }
        const bool due = cyc > s.last_cycle;
        s.last_cycle = cyc;
        if (s.mode != FootMode::kPlanted) continue;
        const double swing_s = (1 - g.duty[f]) / g.freq_hz;
        const double min_stance = 0.5 * g.duty[f] / g.freq_hz;
        if (tau - s.landed_s < min_stance && !overreach[f]) continue;
        double lift_at = -1;
        s.pulled = false;
        if (due) {
          lift_at = a.first_frame * kDt + (cyc + g.offset[f] + g.duty[f] - a.phase0) / g.freq_hz;
          lift_at = std::clamp(lift_at, tau - kDt, tau);
        } else if (overreach[f] ||
                   (s.hold - tl.desired(f, tau)).norm() > 0.5 * std::max(reach, g.sweep_m)) {
          lift_at = tau;  // left behind by an accelerating body
          s.pulled = overreach[f];
        }
        if (lift_at < 0) continue;
        s.mode = FootMode::kSwing;
        s.t0 = lift_at;
        s.t1 = lift_at + swing_s;
        // Land where the body will be at mid-stance, but never beyond reach at touchdown
        // (a slow gait's clock with an accelerating body would overreach).
        const Vec3 under = tl.desired(f, s.t1);
        Vec3 ahead = tl.desired(f, s.t1 + 0.5 * g.duty[f] / g.freq_hz) - under;
        const double max_ahead = 0.45 * std::max(reach, g.sweep_m);
        if (ahead.norm() > max_ahead) ahead = ahead.normalized() * max_ahead;
        s.to = under + ahead;
        s.lift_m = g.lift_m;
        // (Small feet stay within a centimetre of the floor for much of their swing: they go
        // straight to the landing spot instead.)
        s.follow = g.lift_m >= 0.04;
        s.body0 = lerp(tl.anchor[std::max(fr - 1, 0)], tl.anchor[fr], 1.0 - (tau - lift_at) / kDt);
      }
    } else {
      // One foot at a time, or two that support each other: diagonal partners (turning), or a
      // pair while the posture changes (both hind feet come forward to sit).
      const ActionInstance& a = acts[own];
      const double t_local = tau - a.first_frame * kDt;
      const bool posture_change = a.from != a.to && t_local < 2.0;
      const bool turning = a.spec.kind == ActionKind::kTurnInPlace;
      int swinging = -1, n_swinging = 0;
      for (int f = 0; f < kNumFeet; ++f) {
        if (feet[f].mode == FootMode::kSwing) {
          swinging = f;
          ++n_swinging;
        }
      }
      // Leaps and rearing move the feet through carrying, never by stepping.
      const bool airborne_action = a.spec.kind == ActionKind::kJump ||
                                   a.spec.kind == ActionKind::kPounce ||
                                   a.spec.kind == ActionKind::kRearUp;
      if (n_swinging < 2 && !airborne_action) {
        // Folding legs need their feet where the posture puts them: a tighter tolerance.
        const double tol = (turning ? 0.04 : (posture_change ? 0.05 : 0.1)) * h;
        // Look ahead to where the posture is going, so feet step early rather than overreach;
        // when turning, land ahead of the turn so a foot's lag swings from -x to +x.
        const double look =
            posture_change ? (a.to == Posture::kStand ? 0.3 : 0.8) : (turning ? 0.4 : 0.15);
        int best = -1;
        double best_err = tol;
        for (int f = 0; f < kNumFeet; ++f) {
          const FootState& s = feet[f];
          if (overreach[f]) {  // must step, before anything else
            best = f;
            break;
          }
          if (s.mode != FootMode::kPlanted || tau - s.landed_s < (turning ? 0.08 : 0.15)) continue;
          if (n_swinging == 1) {
            const int diagonal = f == kLH ? kRF : f == kRF ? kLH : f == kRH ? kLF : kRH;
            const int pair = f ^ 1;  // LH<->RH, LF<->RF
            const bool ok =
                (turning && swinging == diagonal) || (posture_change && swinging == pair);
            if (!ok || tau - feet[swinging].t0 > 0.12) continue;
          }
          const double err = (s.hold - tl.desired(f, tau + reactive_swing_s + look)).norm();
          if (err > best_err) {
            best_err = err;
            best = f;
          }
        }
        if (best >= 0) {
          FootState& s = feet[best];
          s.mode = FootMode::kSwing;
          s.t0 = tau;
          s.t1 = tau + (turning ? turn_swing_s : reactive_swing_s);
          // Aim ahead (of the turn, of the posture) but land within reach of the body as it
          // is at touchdown.
          const Vec3 under = tl.desired(best, s.t1);
          Vec3 ahead = tl.desired(best, s.t1 + look) - under;
          if (ahead.norm() > 0.45 * reach) ahead = ahead.normalized() * (0.45 * reach);
          s.to = under + ahead;
          s.lift_m = 0.08 * h;
          s.follow = false;
        }
      }
    }
    // Foot positions for this frame.
    const std::array<Vec3, kNumFeet> roots_now = limbRoots(body, p, last_swing);
    for (int f = 0; f < kNumFeet; ++f) {
      FootState& s = feet[f];
      switch (s.mode) {
        case FootMode::kPlanted:
          pos[f] = s.hold;
          break;
        case FootMode::kSwing:
          pos[f] = swingPoint(s, tau, tl.anchor[fr]);
          break;
        case FootMode::kCarried:
          pos[f] = tl.carried(f, fr);
          break;
        case FootMode::kLift: {
          // Up first, then along with the body: a foot still near the floor must not slide.
          const double u = std::clamp((tau - s.t0) / (s.t1 - s.t0), 0.0, 1.0);
          const Vec3 c = tl.carried(f, fr);
          pos[f] = lerp(s.hold, c, smoothstep(u));
          pos[f].y = s.hold.y + (c.y - s.hold.y) * std::sqrt(u);
          break;
        }
        case FootMode::kDrop: {
          const double u = smoothstep((tau - s.t0) / (s.t1 - s.t0));
          pos[f] = s.to + (tl.carried(f, fr) - s.to) * (1 - u);
          break;
        }
      }
      pos[f].y = std::max(pos[f].y, 0.0);
      // A foot in the air stays within its leg's reach (a short swing under a fast body would
      // otherwise arrive over its landing spot before the hip does, and be dragged down).
      if (s.mode != FootMode::kPlanted) {
        const Vec3 root = rotateY(roots_now[f], tl.heading[fr]) + tl.anchor[fr];
        const Vec3 d = pos[f] - root;
        const double reach = 1.025 * legReach(body, f);  // the IK limit, not the comfort limit
        if (d.norm() > reach) pos[f] = root + d * (reach / d.norm());
      }
    }
    buildPose(body, tl.anchor[fr], tl.heading[fr], p, pos, pose, &last_swing);
    clip.setFrame(fr, pose);
  }
}

}  // namespace xmogen::quad
