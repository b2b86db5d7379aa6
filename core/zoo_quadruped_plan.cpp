// Which actions a quadruped species can do, and random plans of 1-3 chained actions (2-10 s).
// Speeds come from the species' walk/trot/top speeds and stay inside what the gait synthesiser
// can do with the species' legs; turns are limited to a plausible yaw rate for the speed.
#include <algorithm>
#include <cmath>
#include <string>

#include "core/zoo_quadruped.h"
#include "core/zoo_quadruped_internal.h"

namespace xmogen {

using namespace quad;

namespace {

bool idHas(const Species& s, std::initializer_list<const char*> words) {
  for (const char* w : words) {
    if (s.id.find(w) != std::string::npos || s.family.find(w) != std::string::npos) return true;
  }
  return false;
}

bool isPredator(const Species& s) {
  return idHas(s, {"felid",    "canid",   "cat",       "lion",     "tiger", "leopard", "cheetah",
                   "lynx",     "jaguar",  "puma",      "cougar",   "dog",   "wolf",    "fox",
                   "coyote",   "jackal",  "hyena",     "meerkat",  "otter", "badger",  "raccoon",
                   "mustelid", "hyaenid", "herpestid", "procyonid"});
}
bool isCanidOrFelid(const Species& s) {
  return idHas(s, {"felid", "canid", "cat", "lion", "tiger", "leopard", "cheetah", "lynx", "jaguar",
                   "puma", "cougar", "dog", "wolf", "fox", "coyote", "jackal"});
}
bool canHop(const Species& s) {
  return isHopper(s) || s.hasGait("hop") || idHas(s, {"rabbit", "hare", "squirrel"});
}

double pick3(Rng& rng, Pace pace, double lo, double mid, double hi) {
  // Disjoint bands so that slow < normal < fast for the same species and gait.
  switch (pace) {
    case Pace::kSlow:
      return rng.uniform(lo, 0.5 * (lo + mid));
    case Pace::kNormal:
      return rng.uniform(0.5 * (lo + mid), 0.5 * (mid + hi));
    case Pace::kFast:
      return rng.uniform(0.5 * (mid + hi), hi);
  }
  return mid;
}

// Ground speed for a locomotion kind and pace, inside the species' range and the legs' reach.
double speedFor(const Species& sp, const QuadBody& body, ActionKind kind, Pace pace, Rng& rng) {
  const double walk = sp.gait.walk_speed_mps > 0 ? sp.gait.walk_speed_mps : 1.0;
  const double trot = sp.gait.trot_speed_mps > walk ? sp.gait.trot_speed_mps : 2.0 * walk;
  const double top = std::max(sp.gait.top_speed_mps, 1.2 * trot);
  double v = walk;
  switch (kind) {
    case ActionKind::kWalk:
      v = pick3(rng, pace, 0.6 * walk, walk, 1.35 * walk);
      break;
    case ActionKind::kWalkBackward:
      v = pick3(rng, pace, 0.2 * walk, 0.35 * walk, 0.5 * walk);
      break;
    case ActionKind::kTrot:
      v = pick3(rng, pace, 0.7 * trot, trot, 1.3 * trot);
      break;
    case ActionKind::kCanter:
      v = pick3(rng, pace, trot * 1.1, trot + 0.2 * (top - trot), trot + 0.35 * (top - trot));
      break;
    case ActionKind::kGallop:
      v = pick3(rng, pace, trot + 0.3 * (top - trot), trot + 0.5 * (top - trot),
                trot + 0.75 * (top - trot));
      break;
    case ActionKind::kHop:
      v = pick3(rng, pace, 0.5 * trot, 0.8 * trot, 1.1 * trot);
      break;
    default:
      break;
  }
  // 90% of what the legs can do: a margin for the bounce, rocking and leaning of real strides.
  const double cap = 0.9 * maxFeasibleSpeed(sp, body, kind);
  if (v > cap) {
    // Keep the pace bands ordered when the cap bites: slow 70%, normal 85%, fast 100% of it.
    v = cap * (pace == Pace::kSlow     ? rng.uniform(0.62, 0.72)
               : pace == Pace::kNormal ? rng.uniform(0.78, 0.88)
                                       : rng.uniform(0.92, 1.0));
  }
  return std::max(v, 0.15 * walk);
}

Pace randomPace(Rng& rng) {
  const int k = rng.below(3);
  return k == 0 ? Pace::kSlow : (k == 1 ? Pace::kNormal : Pace::kFast);
}

double signedTurn(Rng& rng, double lo, double hi) {
  const double mag = rng.uniform(lo, hi);
  return rng.chance(0.5) ? mag : -mag;
}

}  // namespace

std::vector<ActionKind> quadrupedActionsFor(const Species& s) {
  const bool sprawler = isSprawler(s), hopper = isHopper(s);
  const bool heavy = s.mass_kg >= 1500;
  std::vector<ActionKind> out{ActionKind::kWalk,        ActionKind::kWalkBackward,
                              ActionKind::kTurnInPlace, ActionKind::kLookAround,
                              ActionKind::kStandStill,  ActionKind::kSniff};
  if (!hopper && (s.hasGait("trot") || s.hasGait("pace"))) out.push_back(ActionKind::kTrot);
  if (!hopper && !sprawler && s.hasGait("canter")) out.push_back(ActionKind::kCanter);
  // Galloping is in the species' gaits (giraffes, hippos and rhinos gallop without jumping;
  // elephants never do).
  if (!hopper && s.hasGait("gallop") && !idHas(s, {"elephant"})) out.push_back(ActionKind::kGallop);
  if (canHop(s)) out.push_back(ActionKind::kHop);
  if (s.gait.can_jump && !sprawler) out.push_back(ActionKind::kJump);
  // Sitting and lying need legs that fold: the sternal postures built here do not exist for
  // the heaviest animals (they lie on their side) or for giraffes, whose forearm is 3x the
  // humerus and folds at the carpus, a joint this skeleton does not have.
  const double fore_ratio = s.bones[kLeftWrist - 1] / std::max(1e-6, s.bones[kLeftElbow - 1]);
  const bool folds = !heavy && fore_ratio < 3.0;
  // Sitting on the haunches is what carnivores, rodents, hares, pigs and kangaroos do, not
  // hoofed grazers (a sitting horse or cow is a circus trick).
  const bool hoofed = idHas(s, {"equid", "bovid", "cervid", "giraffid", "camelid", "hippopotamid",
                                "rhinocerotid", "elephantid"});
  if (!sprawler && folds && !hoofed) out.push_back(ActionKind::kSit);
  if (folds) {
    out.push_back(ActionKind::kLieDown);
    out.push_back(ActionKind::kStandUp);
  }
  if (!heavy && (!sprawler || idHas(s, {"komodo", "monitor", "varan"})))
    out.push_back(ActionKind::kRearUp);
  if (!sprawler && !isPredator(s)) out.push_back(ActionKind::kGraze);
  // (Kangaroos do not shake like wet dogs; their short forelimbs could not stay planted.)
  if (!sprawler && !hopper) out.push_back(ActionKind::kShake);
  if (isCanidOrFelid(s)) out.push_back(ActionKind::kPlayBow);
  if (s.gait.can_jump && isPredator(s)) out.push_back(ActionKind::kPounce);
  return out;
}

std::vector<ActionSpec> planQuadrupedActions(const Species& s, Rng& rng) {
  const QuadBody body = deriveBody(s);
  const std::vector<ActionKind> can = quadrupedActionsFor(s);
  auto has = [&can](ActionKind k) { return std::find(can.begin(), can.end(), k) != can.end(); };
  const double r = rng.uniform();
  const int n = r < 0.25 ? 1 : (r < 0.65 ? 2 : 3);
  const double h = body.hip_height_m;
  const double body_len = std::max(body.trunk_m + body.bones[kNeck - 1], 0.1);

  std::vector<ActionSpec> plan;
  Posture posture = Posture::kStand;
  double total = 0;
  ActionKind last = ActionKind::kCount;
  for (int i = 0; i < n; ++i) {
    std::vector<WeightedAction> options;
    auto add = [&](ActionKind k, double w) {
      if (has(k) && k != last) options.push_back({k, w});
    };
    if (posture != Posture::kStand) {
      add(ActionKind::kLookAround, 1.0);
      add(ActionKind::kStandStill, 0.6);
      add(ActionKind::kStandUp, 2.0);
    } else {
      add(ActionKind::kWalk, 3.0);
      add(ActionKind::kTrot, 2.0);
      add(ActionKind::kCanter, 1.3);
      add(ActionKind::kGallop, 1.5);
      add(ActionKind::kHop, 2.0);
      // Backing up needs the animal (nearly) stopped first: not straight out of a run.
      if (!isLocomotion(last) || last == ActionKind::kWalk) add(ActionKind::kWalkBackward, 0.7);
      add(ActionKind::kTurnInPlace, 1.2);
      add(ActionKind::kJump, 1.0);
      add(ActionKind::kSit, 1.0);
      add(ActionKind::kLieDown, 0.8);
      add(ActionKind::kRearUp, 0.6);
      add(ActionKind::kLookAround, 0.9);
      add(ActionKind::kGraze, 1.0);
      add(ActionKind::kSniff, 1.0);
      add(ActionKind::kShake, 0.6);
      add(ActionKind::kStandStill, 0.7);
      add(ActionKind::kPlayBow, 0.7);
      add(ActionKind::kPounce, 0.8);
    }
    const ActionKind kind = pickWeighted(options, rng);
    ActionSpec a;
    a.kind = kind;
    a.pace = randomPace(rng);
    const double left = 10.0 - total;
    switch (kind) {
      case ActionKind::kWalk:
      case ActionKind::kTrot:
      case ActionKind::kCanter:
      case ActionKind::kGallop:
      case ActionKind::kHop:
      case ActionKind::kWalkBackward: {
        a.speed_mps = speedFor(s, body, kind, a.pace, rng);
        const bool fast = kind == ActionKind::kGallop || kind == ActionKind::kCanter;
        a.duration_s = rng.uniform(2.0, fast ? 4.0 : 6.0);
        // Yaw rate limited by a turning radius of ~1.5 body lengths and by lean at speed.
        const double max_rate = std::min(
            {a.speed_mps / (1.5 * body_len), 0.4 * kGravityMps2 / std::max(a.speed_mps, 0.1), 1.6});
        const double u = rng.uniform();
        if (kind == ActionKind::kWalkBackward) {
          if (u < 0.3) a.turn_deg = signedTurn(rng, 20, 60);
        } else if (u < 0.35) {
          a.turn_deg = signedTurn(rng, 30, 120);
        } else if (u < 0.5 && kind == ActionKind::kWalk) {
          // Walking in circles: more than a full turn.
          a.duration_s = rng.uniform(5.0, 8.0);
          a.turn_deg = signedTurn(rng, 200, 450);
        }
        const double max_turn = radToDeg(max_rate) * std::min(a.duration_s, left);
        if (std::abs(a.turn_deg) > max_turn) a.turn_deg = std::copysign(max_turn, a.turn_deg);
        if (std::abs(a.turn_deg) < 20) a.turn_deg = 0;
        break;
      }
      case ActionKind::kTurnInPlace: {
        // Big animals turn slower on the spot.
        // Big animals turn slower on the spot; the stepping (diagonal pairs, ~0.8 s a cycle)
        // must keep each fore foot within reach of its shoulder, which circles the mid-trunk.
        const double step_limit =
            radToDeg(0.6 * body.max_sweep_m / (std::max(body.pivot_m, 0.05) * 0.8));
        const double rate =
            std::min(rng.uniform(40, 90) * std::clamp(std::sqrt(0.5 / h), 0.35, 1.2), step_limit);
        a.turn_deg = signedTurn(rng, 60, 200);
        a.duration_s = std::clamp(std::abs(a.turn_deg) / rate, 1.5, 6.0);
        a.turn_deg = std::copysign(std::min(std::abs(a.turn_deg), rate * a.duration_s), a.turn_deg);
        break;
      }
      case ActionKind::kJump: {
        a.repeats = 1 + rng.below(3);
        a.speed_mps = rng.chance(0.35) ? 0.0 : rng.uniform(0.3, 0.8) * s.gait.trot_speed_mps;
        const double height = std::max(0.1, (a.speed_mps > 0 ? 0.3 : 0.35) * h);
        const double flight = 2.0 * std::sqrt(2.0 * height / kGravityMps2);
        const double cycle = flight + rng.uniform(0.7, 1.0);
        a.duration_s = a.repeats * cycle;
        break;
      }
      case ActionKind::kPounce: {
        a.duration_s = rng.uniform(2.0, 3.0);
        a.speed_mps = rng.uniform(1.0, 2.0) * body.trunk_m / a.duration_s;
        break;
      }
      case ActionKind::kSit:
        a.duration_s = rng.uniform(2.0, 4.0);
        break;
      case ActionKind::kLieDown:
        a.duration_s = rng.uniform(2.5, 5.0);
        break;
      case ActionKind::kStandUp:
        a.duration_s = rng.uniform(1.6, 2.5);
        break;
      case ActionKind::kRearUp:
        a.duration_s = rng.uniform(2.0, 3.5);
        break;
      case ActionKind::kLookAround:
        a.duration_s = rng.uniform(2.0, 4.0);
        break;
      case ActionKind::kGraze:
        a.duration_s = rng.uniform(2.5, 6.0);
        break;
      case ActionKind::kSniff:
        a.duration_s = rng.uniform(2.0, 5.0);
        break;
      case ActionKind::kShake:
        a.duration_s = rng.uniform(1.2, 2.2);
        break;
      case ActionKind::kStandStill:
        a.duration_s = rng.uniform(1.5, 4.0);
        break;
      case ActionKind::kPlayBow:
        a.duration_s = rng.uniform(1.5, 3.0);
        break;
      default:
        a.duration_s = 2.0;
        break;
    }
    // Fit into the 10 s clip: shorten what can be shortened, otherwise stop the chain here.
    if (a.duration_s > left) {
      // Jumps and turns on the spot have their own timing; posture changes need their time.
      const bool rigid = kind == ActionKind::kJump || kind == ActionKind::kTurnInPlace;
      const double min_s =
          kind == ActionKind::kLieDown ? 2.5
          : (kind == ActionKind::kSit || kind == ActionKind::kRearUp || kind == ActionKind::kPounce)
              ? 2.0
          : kind == ActionKind::kStandUp ? 1.6
                                         : 1.2;
      if (rigid || left < min_s) break;
      if (a.turn_deg != 0) a.turn_deg *= left / a.duration_s;
      if (kind == ActionKind::kPounce) a.speed_mps *= a.duration_s / left;
      a.duration_s = left;
    }
    // Whole frames, so that the clip's length is exactly the sum of its actions.
    a.duration_s = std::round(a.duration_s * kFps) / kFps;
    plan.push_back(a);
    total += a.duration_s;
    last = kind;
    if (kind == ActionKind::kSit) posture = Posture::kSit;
    if (kind == ActionKind::kLieDown) posture = Posture::kLie;
    if (kind == ActionKind::kStandUp) posture = Posture::kStand;
  }
  if (plan.empty()) {
    ActionSpec a;
    a.kind = ActionKind::kStandStill;
    a.duration_s = 2.0;
    plan.push_back(a);
    total = 2.0;
  }
  if (total < 2.0) plan.back().duration_s += std::ceil((2.0 - total) * kFps) / kFps;
  return plan;
}

}  // namespace xmogen
