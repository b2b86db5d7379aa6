// The step scheduler: turns a run of consecutive stepping actions (walk, jog, run, sprint, hop,
// skip, walk backward, sidestep, turn in place) into foot contacts. Footholds come from the root
// track: a foot is placed beside the root where the root will be at its midstance, so stride
// length, arcs, starts and stops all follow from the root's motion, and planted feet never move.
#include <algorithm>
#include <cmath>

#include "core/zoo_biped_internal.h"

namespace xmogen::biped {

namespace {

// One contact of a gait cycle: which foot (0 = lead, 1 = the other), when it lands and how long
// it stays, as fractions of the stride.
struct CycleEvent {
  int foot_rel;
  double on, dur;
  double lift_after;  // swing height after this contact, as a fraction of the gait's lift
};

int cycleEvents(const ActionSpec& spec, const BipedGait& g, CycleEvent* ev) {
  switch (spec.kind) {
    case ActionKind::kHop:
      ev[0] = {0, 0.0, g.duty, 1.0};
      return 1;
    case ActionKind::kSkip:
      // Step, hop on the same foot, then the other foot steps and hops (L L R R).
      ev[0] = {0, 0.0, 0.15, 0.3};
      ev[1] = {0, 0.27, 0.13, 1.0};
      ev[2] = {1, 0.5, 0.15, 0.3};
      ev[3] = {1, 0.77, 0.13, 1.0};
      return 4;
    default:
      ev[0] = {0, 0.0, g.duty, 1.0};
      ev[1] = {1, 0.5, g.duty, 1.0};
      return 2;
  }
}

Contact foothold(const Dims& d, const RootTrack& root, const BipedGait& g, int foot, double t_on,
                 double dur, double lift) {
  const RootSample r = root.at(t_on + g.place * dur);
  const double sx = foot == kLeft ? 1.0 : -1.0;
  Contact c;
  c.t_on = t_on;
  c.t_off = t_on + dur;
  c.ankle = Vec3{r.x, 0, r.z} + rotateY({sx * 0.5 * g.width_m, 0, 0}, r.heading);
  c.ankle.y = d.ankle_height_m;
  c.yaw = r.heading + sx * g.toe_out_rad;
  c.pitch_on = g.pitch_on;
  c.pitch_off = g.pitch_off;
  c.roll_on_s = g.roll_on * dur;
  c.roll_off_s = g.roll_off * dur;
  c.swing_after = Swing::kStep;
  c.lift_m = lift;
  return c;
}

int hopFoot(const ActionSpec& spec, int due) {
  if (spec.side == Side::kLeft) return kLeft;
  if (spec.side == Side::kRight) return kRight;
  return due;
}

}  // namespace

int firstSteppingFoot(const ActionSlot& slot) {
  const ActionSpec& s = slot.spec;
  switch (s.kind) {
    case ActionKind::kSidestep:
      return s.side == Side::kRight ? kRight : kLeft;  // lead with the foot on the travel side
    case ActionKind::kHop:
      return hopFoot(s, slot.var[0] < 0.5 ? kLeft : kRight);
    case ActionKind::kTurnInPlace:
      return s.turn_deg >= 0 ? kLeft : kRight;  // open the stance towards the turn
    default:
      return slot.var[0] < 0.5 ? kLeft : kRight;
  }
}

double scheduleSteps(const Dims& d, const RootTrack& root, const std::vector<ActionSlot>& slots,
                     int i0, int i1, bool from_clip_start, bool to_clip_end, double clip_end_s,
                     std::array<std::vector<Contact>, 2>* contacts) {
  auto& lists = *contacts;
  const size_t first_new[2] = {lists[0].size(), lists[1].size()};
  int foot = firstSteppingFoot(slots[i0]);
  const BipedGait g0 = gaitFor(d, slots[i0].motion_spec);
  double tau;
  if (from_clip_start) {
    tau = -g0.cycle_s;  // start mid-stride: the first contacts lie before frame 0
  } else {
    tau = slots[i0].t_start + (1.0 - g0.duty) * g0.cycle_s + 0.02;
  }
  CycleEvent ev[4];
  for (int i = i0; i <= i1; ++i) {
    const ActionSlot& slot = slots[i];
    BipedGait g = gaitFor(d, slot.motion_spec);
    g.width_m *= 0.85 + 0.3 * slot.var[4];  // personal step width
    const int n = cycleEvents(slot.spec, g, ev);
    const bool hop = slot.spec.kind == ActionKind::kHop;
    const double t_end = (i == i1 && to_clip_end) ? clip_end_s + 1.5 : slot.t1;
    const double T = g.cycle_s;
    double cruise_f, cruise_s;
    cruiseVelocity(slot.motion_spec, &cruise_f, &cruise_s);
    const double cruise = std::hypot(cruise_f, cruise_s);
    int lead = foot;
    if (hop) {
      lead = hopFoot(slot.spec, foot);
      if (lead != foot && tau < t_end) {
        // The due foot lands first; the hop leg then takes over half a hop later.
        const Contact c = foothold(d, root, g, foot, tau, 0.6 * T, g.lift_m);
        pushContact(&lists[foot], c, (1.0 - g.duty) * T, Swing::kStep, g.lift_m);
        tau += 0.5 * T;
      }
    }
    bool first_hop = hop;
    const double tau0 = tau;
    bool stop = false;
    for (int cyc = 0; !stop; ++cyc) {
      for (int e = 0; e < n; ++e) {
        const double t_on = tau0 + (cyc + ev[e].on) * T;
        const int f = ev[e].foot_rel == 0 ? lead : 1 - lead;
        if (t_on >= t_end) {
          tau = t_on;
          foot = f;
          if (slot.spec.kind == ActionKind::kSkip && e % 2 == 1) {
            // Leaving a skip between a step and its hop: the other foot steps next instead of
            // the hop turning into a rushed step.
            tau = tau0 + (cyc + (e + 1 < n ? ev[e + 1].on : 1.0)) * T;
            foot = 1 - f;
          }
          stop = true;
          break;
        }
        double dur = ev[e].dur * T;
        const bool runs = g.running && !hop && slot.spec.kind != ActionKind::kSkip;
        if (runs) {
          // Running slowly (starting, stopping) means longer contacts: no flight at a jog's
          // first and last strides, double support instead.
          const RootSample r = root.at(t_on);
          const double k =
              std::clamp(std::hypot(r.v_fwd, r.v_side) / std::max(cruise, 0.1), 0.0, 1.0);
          dur = lerpD(0.62, ev[e].dur, k) * T;
        }
        const double lift = g.lift_m * ev[e].lift_after;
        Contact c = foothold(d, root, g, f, t_on, dur, lift);
        if (slot.spec.kind == ActionKind::kSkip && (e == 1 || e == 3) && !lists[f].empty()) {
          // The hop of a skip is mostly upward: the foot lands only a little ahead of where it
          // took off, and the body travels over it.
          const Contact& prev = lists[f].back();
          const double prev_mid = std::isfinite(prev.t_on)
                                      ? prev.t_on + g.place * (prev.t_off - prev.t_on)
                                      : prev.t_off;
          const RootSample r0 = root.at(prev_mid);
          const RootSample r1 = root.at(t_on + g.place * dur);
          c.ankle = prev.ankle + Vec3{r1.x - r0.x, 0, r1.z - r0.z} * 0.5;
        }
        // Swing time: from the end of the same foot's previous contact in the cycle.
        int pe = e;
        double back = 0;
        do {
          pe = pe == 0 ? n - 1 : pe - 1;
          if (pe == n - 1) back += 1.0;
        } while (ev[pe].foot_rel != ev[e].foot_rel);
        const double swing =
            runs ? T - dur : std::max(0.05, ev[e].on + back - ev[pe].on - ev[pe].dur) * T;
        pushContact(&lists[f], c, swing, Swing::kStep, g.lift_m);
        if (from_clip_start && lists[f].size() == 1) lists[f][0].t_on = -kInf;
        if (first_hop) {
          // Lift the free leg into its held position just after the first hop lands.
          if (lists[1 - f].empty()) {
            // Clip starts hopping: the free leg has been up since before frame 0.
            const RootSample r = root.at(t_on);
            Contact up = standingContact(d, 1 - f, {r.x, 0, r.z}, r.heading);
            up.t_on = -kInf;
            up.t_off = t_on - 1.0;
            lists[1 - f].push_back(up);
          }
          Contact& free = lists[1 - f].back();
          free.t_off = std::max(std::min(free.t_off, t_on + 0.05), free.t_on + 0.08);
          free.swing_after = Swing::kHold;
          free.lift_m = 0.3 * d.leg_m;
          first_hop = false;
        }
      }
    }
    if (hop && !lists[lead].empty() && lists[lead].back().t_on >= tau0) {
      // Leaving a hop: the hop foot stays down after its last landing and the free foot comes
      // down beside it during that stance, so there is no last flight with both feet up.
      Contact& last = lists[lead].back();
      last.t_off = kInf;
      tau = last.t_on + 0.3 * T;
      foot = 1 - lead;
    } else if (hop) {
      foot = 1 - lead;
    }
  }
  // Safety net for abrupt speed changes (walk into sprint): a foot lifts before the body
  // outruns it and lands only once the body is within reach, so a planted foot is never dragged.
  const double limit = 0.6 * d.leg_m;
  for (int f = 0; f < 2; ++f) {
    for (size_t k = first_new[f]; k < lists[f].size(); ++k) {
      Contact& c = lists[f][k];
      if (!std::isfinite(c.t_on) || !std::isfinite(c.t_off)) continue;
      auto dist = [&](double t) {
        const Vec3 g = root.ground(t);
        return std::hypot(c.ankle.x - g.x, c.ankle.z - g.z);
      };
      // Closest approach of the body to the foot; the lateral offset there is allowed on top.
      double t_min = c.t_on, d_min = dist(c.t_on);
      for (double t = c.t_on; t <= c.t_off; t += 0.0125) {
        if (dist(t) < d_min) {
          d_min = dist(t);
          t_min = t;
        }
      }
      const double reach = std::hypot(limit, d_min);
      for (double t = t_min; t < c.t_off; t += 0.0125) {
        if (dist(t) > reach) {
          c.t_off = std::max(t, c.t_on + 0.08);
          break;
        }
      }
      for (double t = t_min; t > c.t_on; t -= 0.0125) {
        if (dist(t) > reach) {
          c.t_on = std::min(t, c.t_off - 0.08);
          break;
        }
      }
    }
  }
  if (to_clip_end) {
    // A foot still in the air at the end (hop's free leg) gets a landing after the clip, so its
    // swing spans every remaining frame.
    for (auto& list : lists) {
      if (std::isfinite(list.back().t_off)) {
        Contact later = list.back();
        later.t_on = std::max(clip_end_s, list.back().t_off) + 5.0;
        later.t_off = kInf;
        list.push_back(later);
      }
    }
    return clip_end_s;
  }

  // Settle: after the root has stopped, bring each foot that is airborne or out of place to a
  // standing foothold with a quick step; the others simply stay planted.
  const double t_stop = slots[i1].t1;
  const RootSample r_end = root.at(t_stop);
  const Vec3 ground{r_end.x, 0, r_end.z};
  const double swing = 0.3 * std::sqrt(d.size), spacing = 0.32 * std::sqrt(d.size);
  // The foot that touched down last stays down (its next step was never scheduled), so the
  // stop never ends on a flight; the other foot comes down first.
  const int anchor = lists[kLeft].back().t_on >= lists[kRight].back().t_on ? kLeft : kRight;
  if (lists[anchor].back().swing_after != Swing::kHold) lists[anchor].back().t_off = kInf;
  double t = std::max({tau, t_stop - 0.1, lists[1 - anchor].back().t_on + 0.15});
  double settled = t_stop;
  for (int k = 0; k < 2; ++k) {
    const int f = k == 0 ? 1 - anchor : anchor;
    Contact target = standingContact(d, f, ground, r_end.heading);
    Contact& last = lists[f].back();
    const bool airborne = last.t_off < t + 0.02;
    const bool misplaced = (last.ankle - target.ankle).norm() > 0.02 * d.size ||
                           std::abs(wrapAngle(last.yaw - target.yaw)) > 0.08;
    if (airborne || misplaced) {
      target.t_on = t;
      pushContact(&lists[f], target, swing, Swing::kStep, std::max(0.06 * d.leg_m, 0.035));
      settled = t;
      t += spacing;
    } else {
      last.t_off = kInf;
    }
  }
  return settled + 0.05;
}

}  // namespace xmogen::biped
