// Gait choice and timing for quadrupeds (numbers from ../shared/species/gait_facts.md):
// footfall phases (§4), duty factors (§3, §12), stride length from the Froude number
// SL = 2.3 h Fr^0.3 (§2), trunk bounce amplitudes (§5).
#include <algorithm>
#include <cmath>
#include <string>

#include "core/zoo_quadruped_internal.h"

namespace xmogen::quad {

namespace {

bool nameHas(const Species& s, std::initializer_list<const char*> words) {
  for (const char* w : words) {
    if (s.id.find(w) != std::string::npos || s.family.find(w) != std::string::npos) return true;
  }
  return false;
}

double lerpClamped(double a, double b, double x, double x0, double x1) {
  const double t = std::clamp((x - x0) / (x1 - x0), 0.0, 1.0);
  return a + (b - a) * t;
}

// Highest comfortable stride frequency for a body size: ~2.5 Hz for a horse, ~4-5 Hz for
// cat-sized animals (stride frequency scales about h^-0.35 at equivalent speeds).
double maxStrideHz(const QuadBody& body) {
  return std::clamp(2.6 * std::pow(1.22 / std::max(body.hip_height_m, 0.02), 0.35), 2.0, 5.0);
}

// Stride frequency limit: the size limit above, and a swing of at least 3 frames at 20 fps
// (a rat's 6 Hz trot cannot be drawn at 20 fps; its stride is lengthened instead).
constexpr double kMinSwing_s = 0.15;
double strideHzLimit(const QuadBody& body, double duty) {
  return std::min(maxStrideHz(body), (1.0 - duty) / kMinSwing_s);
}

GaitKind kindFor(const Species& species, const QuadBody& body, ActionKind kind, double froude) {
  switch (kind) {
    case ActionKind::kWalk:
      if (body.hopper) return GaitKind::kPentapedal;
      if (froude > 0.25 && species.hasGait("amble") && !species.hasGait("trot"))
        return GaitKind::kAmble;
      return GaitKind::kWalk;
    case ActionKind::kWalkBackward:
      return GaitKind::kWalk;
    case ActionKind::kTrot:
      return prefersPace(species) ? GaitKind::kPace : GaitKind::kTrot;
    case ActionKind::kCanter:
      return GaitKind::kCanter;
    case ActionKind::kGallop:
      return usesRotaryGallop(species) ? GaitKind::kGallopRotary : GaitKind::kGallopTransverse;
    case ActionKind::kHop:
      if (body.hopper) return GaitKind::kBipedalHop;
      return species.hasGait("hop") ? GaitKind::kHalfBound : GaitKind::kBound;
    default:
      return GaitKind::kWalk;
  }
}

}  // namespace

double maxStanceSweep(const QuadBody& body) { return body.max_sweep_m; }

bool isSprawler(const Species& s) {
  return nameHas(s, {"komodo", "crocodil", "crocodyl", "alligator", "caiman", "monitor", "lizard",
                     "iguana", "reptil", "varan", "sprawl"});
}
bool isHopper(const Species& s) {
  return nameHas(s, {"kangaroo", "wallaby", "wallaroo", "macropod", "hopper"});
}
bool usesRotaryGallop(const Species& s) {
  return nameHas(s, {"felid",     "canid",    "ursid",   "cat",       "lion",     "tiger",
                     "leopard",   "cheetah",  "lynx",    "jaguar",    "puma",     "cougar",
                     "dog",       "wolf",     "fox",     "coyote",    "jackal",   "hyena",
                     "bear",      "panda",    "rabbit",  "hare",      "squirrel", "rat",
                     "mouse",     "raccoon",  "badger",  "otter",     "meerkat",  "rodent",
                     "lagomorph", "mustelid", "leporid", "procyonid", "hyaenid",  "herpestid"});
}
bool prefersPace(const Species& s) {
  if (nameHas(s, {"camel", "dromedary", "giraffe", "okapi", "llama", "alpaca"})) return true;
  return s.hasGait("pace") && !s.hasGait("trot");
}

Gait gaitFor(const Species& species, const QuadBody& body, ActionKind kind, double speed_mps,
             bool left_lead) {
  const double h = body.hip_height_m;
  const double v = std::abs(speed_mps);
  const double fr = v * v / (kGravityMps2 * h);
  Gait g;
  g.kind = kindFor(species, body, kind, fr);
  auto set = [&g](double lh, double rh, double lf, double rf) { g.offset = {lh, rh, lf, rf}; };
  double df = 0.6;
  int bounces_per_stride = 2;
  switch (g.kind) {
    case GaitKind::kWalk: {
      // Lateral sequence LH-LF-RH-RF; limb phase drifts from 0.25 toward the trot (§12.4).
      const double lp = lerpClamped(0.25, 0.33, fr, 0.05, 0.5);
      set(0, 0.5, lp, 0.5 + lp);
      df = lerpClamped(0.75, 0.55, fr, 0.05, 0.5);
      g.lift_m = 0.08 * h;
      g.bounce_m = 0.02 * h;
      break;
    }
    case GaitKind::kAmble:  // elephant fast walk: LS singlefoot, low duty, no suspension
      set(0, 0.5, 0.25, 0.75);
      df = lerpClamped(0.55, 0.4, fr, 0.25, 1.0);
      g.lift_m = 0.07 * h;
      g.bounce_m = 0.012 * h;
      break;
    case GaitKind::kPentapedal:  // kangaroo slow gait: hind pair together, fore pair together
      set(0, 0, 0.5, 0.5);
      df = 0.6;
      g.lift_m = 0.06 * h;
      g.bounce_m = 0.02 * h;
      bounces_per_stride = 1;
      break;
    case GaitKind::kPace:  // lateral pairs (camels, giraffes, okapi, llamas)
      set(0, 0.5, 0.03, 0.53);
      df = lerpClamped(0.45, 0.35, fr, 0.3, 2.5);
      g.lift_m = 0.12 * h;
      g.bounce_m = 0.03 * h;
      g.vaulting = false;
      break;
    case GaitKind::kTrot:  // diagonal pairs LF+RH, RF+LH
      set(0, 0.5, 0.5, 0.0);
      df = lerpClamped(0.45, 0.3, fr, 0.3, 2.5);
      g.lift_m = 0.12 * h;
      g.bounce_m = 0.03 * h;
      g.vaulting = false;
      break;
    case GaitKind::kCanter:  // 3-beat: trailing hind, diagonal pair, leading fore, suspension
      if (left_lead)
        set(0.3, 0, 0.5, 0.3);
      else
        set(0, 0.3, 0.3, 0.5);
      df = 0.4;
      g.lift_m = 0.16 * h;
      g.bounce_m = 0.04 * h;
      g.vaulting = false;
      bounces_per_stride = 1;
      break;
    case GaitKind::kGallopTransverse:  // LH, RH, LF, RF (right lead), one suspension
      if (left_lead)
        set(0.1, 0, 0.5, 0.4);
      else
        set(0, 0.1, 0.4, 0.5);
      df = lerpClamped(0.3, 0.2, fr, 2.5, 10.0);
      g.lift_m = 0.18 * h;
      g.bounce_m = 0.04 * h;
      g.vaulting = false;
      bounces_per_stride = 1;
      break;
    case GaitKind::kGallopRotary:  // LH, RH, RF, LF: two suspensions
      if (left_lead)
        set(0.1, 0, 0.5, 0.6);
      else
        set(0, 0.1, 0.6, 0.5);
      df = lerpClamped(0.3, 0.2, fr, 2.5, 10.0);
      g.lift_m = 0.18 * h;
      g.bounce_m = 0.04 * h;
      g.vaulting = false;
      bounces_per_stride = 1;
      break;
    case GaitKind::kHalfBound:  // hinds nearly together, fores staggered (rabbit, squirrel)
      set(0, 0.05, 0.5, 0.6);
      df = lerpClamped(0.35, 0.25, fr, 1.0, 6.0);
      g.lift_m = 0.2 * h;
      g.bounce_m = 0.06 * h;
      g.vaulting = false;
      bounces_per_stride = 1;
      break;
    case GaitKind::kBound:  // hinds together, fores together
      set(0, 0, 0.5, 0.5);
      df = lerpClamped(0.35, 0.25, fr, 1.0, 6.0);
      g.lift_m = 0.2 * h;
      g.bounce_m = 0.06 * h;
      g.vaulting = false;
      bounces_per_stride = 1;
      break;
    case GaitKind::kBipedalHop:  // kangaroo: both hind feet in phase, fore feet carried
      set(0, 0, 0, 0);
      df = 0.35;
      g.lift_m = 0.15 * h;
      g.bounce_m = 0.08 * h;
      g.vaulting = false;
      g.fore_carried = true;
      bounces_per_stride = 1;
      break;
  }
  if (body.sprawler) g.lift_m *= 0.7;
  // Fore limbs carry ~60% of the weight at the walk: slightly longer stance (§3).
  g.duty = {df, df, std::min(0.85, df + (g.vaulting ? 0.03 : 0.0)),
            std::min(0.85, df + (g.vaulting ? 0.03 : 0.0))};
  // Stride from the Froude number, then frequency, bounded by what the legs can do.
  const double sl = 2.3 * h * std::pow(std::max(fr, 0.005), 0.3);
  double f = v > 1e-6 ? v / sl : 0.8;
  f = std::clamp(f, 0.5, strideHzLimit(body, std::max(g.duty[0], g.duty[2])));
  // Reach: a long stance is first bought by lowering the trunk (legs more flexed, up to ~15%
  // of the hip height, 20% in a gallop), and only then by a higher stride frequency.
  const double duty = std::max(g.duty[0], g.duty[2]);
  const double want = v * duty / f;
  const bool galloping = g.kind == GaitKind::kGallopRotary || g.kind == GaitKind::kGallopTransverse;
  const double max_crouch = (galloping ? 0.2 : 0.15) * h;
  double crouch = 0;
  if (stanceSweep(body, 0) < want) {
    double lo = 0, hi = max_crouch;
    if (stanceSweep(body, hi) > want) {
      for (int i = 0; i < 16; ++i) {
        const double mid = 0.5 * (lo + hi);
        (stanceSweep(body, mid) < want ? lo : hi) = mid;
      }
    }
    crouch = hi;
  }
  g.crouch_m = crouch;
  g.sweep_m = stanceSweep(body, crouch);
  if (want > g.sweep_m) f = v * duty / g.sweep_m;
  g.freq_hz = f;
  g.bounces_per_stride = bounces_per_stride;
  return g;
}

double maxFeasibleSpeed(const Species& species, const QuadBody& body, ActionKind kind) {
  // Feasible: the stride frequency the legs' reach asks for stays within the frequency limit.
  auto feasible = [&](double v) {
    const Gait g = gaitFor(species, body, kind, v, false);
    return g.freq_hz <= 1.001 * strideHzLimit(body, std::max(g.duty[0], g.duty[2]));
  };
  double lo = 0.05, hi = std::max(species.gait.top_speed_mps, 1.0);
  if (feasible(hi)) {
    lo = hi;
  } else {
    for (int i = 0; i < 24; ++i) {
      const double mid = 0.5 * (lo + hi);
      (feasible(mid) ? lo : hi) = mid;
    }
  }
  double v = lo;
  if (kind == ActionKind::kWalk || kind == ActionKind::kWalkBackward)
    v = std::min(v, std::sqrt(0.8 * kGravityMps2 * body.hip_height_m));
  return v;
}

}  // namespace xmogen::quad
