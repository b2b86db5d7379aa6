// What a human can do, and the random plans of 1-3 chained actions (2-10 s in total). Speeds
// come from the build's gait row (walk / jog / top speed) and the pace; turns, repeats and sides
// vary; the posture is tracked so a seated or lying person only does what makes sense there.
#include <algorithm>
#include <cmath>

#include "core/motion_clip.h"
#include "core/zoo_biped.h"
#include "core/zoo_biped_internal.h"

namespace xmogen {

namespace {

using biped::Posture;

constexpr double kMaxClip_s = 10.0, kMinClip_s = 2.0;

double legSize(const Species& s) {
  return (s.bones[kLeftKnee - 1] + s.bones[kLeftAnkle - 1]) / 0.859;
}

Pace drawPace(Rng& rng) {
  const double u = rng.uniform();
  return u < 0.3 ? Pace::kSlow : (u < 0.75 ? Pace::kNormal : Pace::kFast);
}

// Picks a value for the pace: slow / normal / fast bands with a little jitter.
double byPace(Pace p, double slow, double normal, double fast, Rng& rng) {
  const double base = p == Pace::kSlow ? slow : (p == Pace::kNormal ? normal : fast);
  return base * rng.uniform(0.93, 1.07);
}

Side drawSide(Rng& rng) { return rng.chance(0.5) ? Side::kLeft : Side::kRight; }
double drawSign(Rng& rng) { return rng.chance(0.5) ? 1.0 : -1.0; }

// Heading change of a locomotion action: mostly straight, often a bend, sometimes a full circle.
double drawArc(Rng& rng, double p_bend, double max_bend, double p_circle, double* duration_s) {
  const double u = rng.uniform();
  if (u < p_circle) {
    *duration_s = std::max(*duration_s, rng.uniform(5.5, 8.0));
    return drawSign(rng) * std::round(rng.uniform(330, 450) / 5) * 5;
  }
  if (u < p_circle + p_bend) return drawSign(rng) * std::round(rng.uniform(30, max_bend) / 5) * 5;
  return 0;
}

ActionSpec makeSpec(ActionKind kind, const Species& sp, Posture posture, Rng& rng) {
  const double size = legSize(sp);
  const double rs = std::sqrt(size);
  const double walk = sp.gait.walk_speed_mps, jog = sp.gait.trot_speed_mps,
               top = sp.gait.top_speed_mps;
  ActionSpec s;
  s.kind = kind;
  s.pace = drawPace(rng);
  switch (kind) {
    case ActionKind::kWalk:
      s.speed_mps = walk * byPace(s.pace, 0.7, 1.0, 1.25, rng);
      s.duration_s = rng.uniform(2.8, 5.0);
      s.turn_deg = drawArc(rng, 0.3, 160, 0.15, &s.duration_s);
      break;
    case ActionKind::kTrot:  // jog
      s.speed_mps = jog * byPace(s.pace, 0.82, 1.0, 1.15, rng);
      s.duration_s = rng.uniform(2.8, 4.5);
      s.turn_deg = drawArc(rng, 0.3, 120, 0.1, &s.duration_s);
      break;
    case ActionKind::kRun: {
      const double fast = std::max(1.3 * jog, 0.7 * top);
      s.speed_mps = byPace(s.pace, 1.18 * jog, 0.5 * (1.18 * jog + fast), fast, rng);
      s.speed_mps = std::min(s.speed_mps, 0.85 * top);
      s.duration_s = rng.uniform(3.2, 4.5);
      s.turn_deg = drawArc(rng, 0.3, 90, 0.0, &s.duration_s);
      break;
    }
    case ActionKind::kGallop:  // sprint
      // Sprints stay below ~0.88 of the top speed so that the acceleration from a standstill
      // still fits in the action at a mean of speed_mps.
      s.speed_mps = top * std::min(0.88, byPace(s.pace, 0.76, 0.81, 0.86, rng));
      s.duration_s = rng.uniform(3.4, 4.5);
      s.turn_deg = drawArc(rng, 0.2, 45, 0.0, &s.duration_s);
      break;
    case ActionKind::kHop:
      s.speed_mps = size * byPace(s.pace, 0.4, 0.7, 1.0, rng);
      s.duration_s = rng.uniform(2.6, 3.6);
      s.side = drawSide(rng);
      s.turn_deg = drawArc(rng, 0.2, 60, 0.0, &s.duration_s);
      break;
    case ActionKind::kSkip:
      s.speed_mps = rs * byPace(s.pace, 1.3, 1.8, 2.3, rng);
      s.duration_s = rng.uniform(2.8, 4.0);
      s.turn_deg = drawArc(rng, 0.25, 90, 0.0, &s.duration_s);
      break;
    case ActionKind::kWalkBackward:
      s.speed_mps = walk * byPace(s.pace, 0.35, 0.5, 0.65, rng);
      s.duration_s = rng.uniform(2.8, 4.0);
      s.turn_deg = drawArc(rng, 0.2, 60, 0.0, &s.duration_s);
      break;
    case ActionKind::kSidestep:
      s.speed_mps = size * byPace(s.pace, 0.3, 0.45, 0.6, rng);
      s.duration_s = rng.uniform(2.8, 4.0);
      s.side = drawSide(rng);
      break;
    case ActionKind::kTurnInPlace: {
      s.turn_deg = drawSign(rng) * std::round(rng.uniform(45, 360) / 5) * 5;
      const double rate = byPace(s.pace, 60, 90, 130, rng);  // deg/s
      s.duration_s = std::clamp(std::abs(s.turn_deg) / rate + 1.0, 2.0, 6.5);
      break;
    }
    case ActionKind::kJump: {
      s.repeats = 1 + rng.below(3);
      s.duration_s = s.repeats * byPace(s.pace, 1.6, 1.4, 1.25, rng) * rs + 0.7;
      if (rng.chance(0.5)) {
        // Forward jumps: at most ~1.2 leg-size metres each.
        const double per_jump = rng.uniform(0.3, 1.1) * size;
        s.speed_mps = per_jump * s.repeats / s.duration_s;
      }
      break;
    }
    case ActionKind::kJumpingJacks:
      s.repeats = 2 + rng.below(5);
      s.duration_s = s.repeats * byPace(s.pace, 1.2, 0.95, 0.78, rng) * rs + 0.7;
      break;
    case ActionKind::kSit:
      s.duration_s = rng.uniform(2.6, 4.0);
      break;
    case ActionKind::kLieDown:
      s.duration_s = posture == Posture::kStanding ? rng.uniform(4.2, 5.5) : rng.uniform(2.6, 3.6);
      break;
    case ActionKind::kStandUp:
      s.duration_s = posture == Posture::kLying ? rng.uniform(3.6, 4.6) : rng.uniform(2.6, 3.6);
      break;
    case ActionKind::kWave:
      s.repeats = 2 + rng.below(4);
      s.side = drawSide(rng);
      s.duration_s = s.repeats * byPace(s.pace, 0.8, 0.6, 0.45, rng) + 1.0;
      break;
    case ActionKind::kKick:
      s.repeats = 1 + rng.below(3);
      s.side = drawSide(rng);
      s.duration_s = s.repeats * byPace(s.pace, 1.35, 1.15, 1.0, rng) * rs + 1.2;
      break;
    case ActionKind::kPunch:
      s.repeats = 2 + rng.below(5);
      s.side = rng.chance(0.4) ? Side::kBoth : drawSide(rng);
      s.duration_s = s.repeats * byPace(s.pace, 0.75, 0.6, 0.45, rng) + 0.9;
      break;
    case ActionKind::kClap:
      s.repeats = 3 + rng.below(6);
      s.duration_s = s.repeats * byPace(s.pace, 0.6, 0.48, 0.38, rng) + 0.8;
      break;
    case ActionKind::kSquat:
      s.repeats = 1 + rng.below(4);
      s.duration_s = s.repeats * byPace(s.pace, 2.3, 1.9, 1.5, rng) * rs + 0.4;
      break;
    case ActionKind::kDance:
      s.duration_s = rng.uniform(3.0, 6.0);
      break;
    case ActionKind::kStretch:
      s.duration_s = byPace(s.pace, 4.8, 4.0, 3.2, rng);
      break;
    case ActionKind::kCrouch:
    case ActionKind::kBow:
    case ActionKind::kRaiseArms:
      s.duration_s = byPace(s.pace, 3.4, 2.8, 2.2, rng);
      break;
    case ActionKind::kLookAround:
      s.duration_s = byPace(s.pace, 4.5, 3.5, 2.6, rng);
      break;
    case ActionKind::kShake:
    case ActionKind::kStandStill:
    default:
      s.duration_s = rng.uniform(2.0, 3.8);
      break;
  }
  return s;
}

// Shortest sensible duration of an action (repeat-based actions shrink by dropping repeats).
double minDuration(ActionKind k) {
  if (isLocomotion(k)) return 2.5;
  if (k == ActionKind::kLieDown || k == ActionKind::kStandUp) return 2.6;
  return 2.0;
}

bool hasRepeats(ActionKind k) {
  switch (k) {
    case ActionKind::kJump:
    case ActionKind::kJumpingJacks:
    case ActionKind::kWave:
    case ActionKind::kKick:
    case ActionKind::kPunch:
    case ActionKind::kClap:
    case ActionKind::kSquat:
      return true;
    default:
      return false;
  }
}

}  // namespace

std::vector<ActionKind> bipedActionsFor(const Species& s) {
  std::vector<ActionKind> kinds = {
      ActionKind::kWalk,        ActionKind::kWalkBackward, ActionKind::kSidestep,
      ActionKind::kTurnInPlace, ActionKind::kSit,          ActionKind::kLieDown,
      ActionKind::kStandUp,     ActionKind::kLookAround,   ActionKind::kShake,
      ActionKind::kStandStill,  ActionKind::kWave,         ActionKind::kKick,
      ActionKind::kPunch,       ActionKind::kCrouch,       ActionKind::kDance,
      ActionKind::kClap,        ActionKind::kRaiseArms,    ActionKind::kBow,
      ActionKind::kSquat,       ActionKind::kStretch};
  if (s.hasGait("run")) {
    kinds.push_back(ActionKind::kTrot);  // jog
    kinds.push_back(ActionKind::kRun);
    // Sprinting needs a top speed well above the jog (a toddler's "run" is its sprint).
    if (s.gait.top_speed_mps > 1.4 * s.gait.trot_speed_mps) kinds.push_back(ActionKind::kGallop);
  }
  if (s.hasGait("hop")) kinds.push_back(ActionKind::kHop);
  if (s.hasGait("skip")) kinds.push_back(ActionKind::kSkip);
  if (s.gait.can_jump) {
    kinds.push_back(ActionKind::kJump);
    kinds.push_back(ActionKind::kJumpingJacks);
  }
  return kinds;
}

std::vector<ActionSpec> planBipedActions(const Species& species, Rng& rng) {
  const std::vector<ActionKind> allowed = bipedActionsFor(species);
  auto can = [&](ActionKind k) {
    return std::find(allowed.begin(), allowed.end(), k) != allowed.end();
  };
  const double u = rng.uniform();
  const int n = u < 0.3 ? 1 : (u < 0.7 ? 2 : 3);
  std::vector<ActionSpec> plan;
  Posture posture = Posture::kStanding;
  double total = 0;
  ActionKind prev = ActionKind::kCount;
  for (int i = 0; i < n; ++i) {
    std::vector<WeightedAction> choices;
    auto add = [&](ActionKind k, double w) {
      if (can(k) && k != prev) choices.push_back({k, w});
    };
    if (posture == Posture::kStanding) {
      add(ActionKind::kWalk, 5);
      add(ActionKind::kTrot, 2);
      add(ActionKind::kRun, 2);
      add(ActionKind::kGallop, 0.8);
      add(ActionKind::kHop, 1);
      add(ActionKind::kSkip, 1);
      add(ActionKind::kWalkBackward, 1.5);
      add(ActionKind::kSidestep, 1.5);
      add(ActionKind::kTurnInPlace, 2);
      add(ActionKind::kJump, 2);
      add(ActionKind::kJumpingJacks, 1);
      add(ActionKind::kSit, 1.5);
      add(ActionKind::kLieDown, 0.8);
      for (ActionKind k :
           {ActionKind::kLookAround, ActionKind::kShake, ActionKind::kStandStill, ActionKind::kWave,
            ActionKind::kKick, ActionKind::kPunch, ActionKind::kCrouch, ActionKind::kDance,
            ActionKind::kClap, ActionKind::kRaiseArms, ActionKind::kBow, ActionKind::kSquat,
            ActionKind::kStretch})
        add(k, 1);
    } else {
      // Seated or lying: only what makes sense there, standing up most often. (The synthesiser
      // also handles sit -> lie down, but plans keep to the list the captions expect.)
      add(ActionKind::kStandUp, 3);
      add(ActionKind::kLookAround, 1);
      add(ActionKind::kWave, 1);
      add(ActionKind::kClap, 0.7);
      add(ActionKind::kStandStill, 1);
    }
    const ActionKind kind = pickWeighted(choices, rng);
    ActionSpec spec = makeSpec(kind, species, posture, rng);
    const double room = std::round((kMaxClip_s - total) * kFps) / kFps;
    if (spec.duration_s > room) {
      if (hasRepeats(kind)) {
        // Drop repeats until it fits, keeping the per-repeat time.
        const double per = (spec.duration_s - 0.9) / spec.repeats;
        const double per_jump_m = spec.speed_mps * spec.duration_s / spec.repeats;
        while (spec.repeats > 1 && spec.duration_s > room) {
          --spec.repeats;
          spec.duration_s = spec.repeats * per + 0.9;
        }
        if (kind == ActionKind::kJump)
          spec.speed_mps = per_jump_m * spec.repeats / std::min(spec.duration_s, room);
      }
      if (spec.duration_s > room) {
        // Squeezing would make the repeats too fast to be natural.
        if (room < minDuration(kind) || hasRepeats(kind)) break;
        // Arcs keep their turn rate when shortened.
        if (isLocomotion(kind)) spec.turn_deg *= room / spec.duration_s;
        if (kind == ActionKind::kTurnInPlace)
          spec.turn_deg *= std::max(0.5, (room - 1.0) / (spec.duration_s - 1.0));
        spec.duration_s = room;
      }
    }
    spec.turn_deg = std::round(spec.turn_deg);
    // Whole frames, so the clip length is exactly the sum of the durations.
    spec.duration_s = std::min(std::round(spec.duration_s * kFps) / kFps, room);
    plan.push_back(spec);
    total += spec.duration_s;
    prev = kind;
    if (kind == ActionKind::kSit) posture = Posture::kSeated;
    if (kind == ActionKind::kLieDown) posture = Posture::kLying;
    if (kind == ActionKind::kStandUp) posture = Posture::kStanding;
  }
  if (total < kMinClip_s) plan.back().duration_s += kMinClip_s - total;
  return plan;
}

}  // namespace xmogen
