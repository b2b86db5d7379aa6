// Biped gaits: stride, duty factor and foot roll from speed and leg length (gait_facts.md §2, §7,
// §12), and the body controls of stepping actions, driven by where the feet actually are so the
// arms always swing against the legs, whatever the step pattern (starts, stops, arcs, turns).
#include <algorithm>
#include <cmath>

#include "core/zoo_biped_internal.h"

namespace xmogen::biped {

namespace {

// Alexander (1976): stride / leg length = 2.3 Fr^0.3, with Fr = v^2 / (g h).
double froude(const Dims& d, double v) { return v * v / (kGravityMps2 * d.hip_height_m); }
double alexanderStride(const Dims& d, double v) {
  return 2.3 * d.hip_height_m * std::pow(std::max(froude(d, v), 0.005), 0.3);
}
// 0 for children and adults, 1 for a two-year-old's leg length (0.35 m).
double toddlerness(const Dims& d) { return std::clamp((0.55 - d.size) / 0.14, 0.0, 1.0); }

}  // namespace

void cruiseVelocity(const ActionSpec& spec, double* v_fwd, double* v_side) {
  *v_fwd = 0;
  *v_side = 0;
  switch (spec.kind) {
    case ActionKind::kWalkBackward:
      *v_fwd = -std::abs(spec.speed_mps);
      break;
    case ActionKind::kSidestep:
      *v_side = spec.side == Side::kRight ? -std::abs(spec.speed_mps) : std::abs(spec.speed_mps);
      break;
    case ActionKind::kTurnInPlace:
      break;
    default:
      if (isLocomotion(spec.kind)) *v_fwd = std::abs(spec.speed_mps);
      break;
  }
}

BipedGait gaitFor(const Dims& d, const ActionSpec& spec) {
  BipedGait g;
  const double v = std::max(std::abs(spec.speed_mps), 0.05);
  const double fr = froude(d, v);
  const double leg = d.leg_m;
  const double root_size = std::sqrt(d.size);
  switch (spec.kind) {
    case ActionKind::kWalk:
    case ActionKind::kWalkBackward: {
      const bool back = spec.kind == ActionKind::kWalkBackward;
      const double stride = alexanderStride(d, v) * (back ? 0.75 : 1.0);
      g.cycle_s = std::clamp(stride / v, 0.55 * root_size, 1.7 * root_size);
      // Duty factor 0.68 at a stroll down to ~0.6 at a brisk walk (human stance 60%, §7).
      g.duty = std::clamp(0.68 - 0.35 * fr, 0.58, 0.7);
      g.lift_m = (0.08 + 0.05 * std::min(fr / 0.3, 1.0)) * leg;
      if (back) {
        // Walking backwards lands on the ball of the foot and lifts the toes last.
        g.pitch_on = -0.25;
        g.pitch_off = 0.15;
        g.roll_on = 0.15;
        g.roll_off = 0.2;
      } else {
        g.pitch_on = 0.26;   // heel strike, toes ~15 degrees up
        g.pitch_off = -0.6;  // toe-off, heel ~34 degrees up
        g.roll_on = 0.14;
        g.roll_off = 0.35;
      }
      // Toddlers walk with a wide base (Bril & Breniere 1992).
      g.width_m = (0.8 + 1.2 * toddlerness(d)) * d.stance_width_m;
      g.bob_m = 0.045 * d.hip_height_m * std::clamp(v / std::max(d.walk_mps, 0.3), 0.35, 1.2);
      break;
    }
    case ActionKind::kTrot:
    case ActionKind::kRun:
    case ActionKind::kGallop: {
      const double stride = alexanderStride(d, v);
      g.cycle_s = std::clamp(stride / v, 0.42 * root_size, 0.95 * root_size);
      // Stance shrinks with speed: ~0.43 jogging, ~0.27 sprinting (running contact 0.2-0.3 s).
      g.duty = std::clamp(0.46 - 0.027 * fr, 0.25, 0.44);
      g.lift_m = (0.16 + 0.05 * std::min(fr, 5.0)) * leg;
      g.pitch_on = -0.08;  // mid/forefoot landing
      g.pitch_off = -0.75;
      g.roll_on = 0.2;
      g.roll_off = 0.55;
      g.width_m = 0.45 * d.stance_width_m;
      g.place = 0.42;  // touchdown a little ahead, more of the stance behind the hip
      g.bob_m = std::clamp(0.03 + 0.01 * fr, 0.03, 0.08) * d.hip_height_m;
      g.running = true;
      break;
    }
    case ActionKind::kHop:
      g.cycle_s = 0.55 * root_size;
      g.duty = 0.45;
      g.lift_m = 0.08 * leg;
      g.pitch_on = -0.25;
      g.pitch_off = -0.6;
      g.roll_on = 0.3;
      g.roll_off = 0.45;
      g.width_m = 0.3 * d.stance_width_m;
      g.bob_m = 0.05 * d.hip_height_m;
      g.running = true;
      break;
    case ActionKind::kSkip:
      // One step-hop takes ~0.35 s for an adult: a stride (both feet) is two of them.
      g.cycle_s = 0.72 * root_size;
      g.duty = 0.2;  // per contact; a skip has two contacts per foot per stride
      g.lift_m = 0.3 * leg;
      g.pitch_on = -0.15;
      g.pitch_off = -0.6;
      g.roll_on = 0.3;
      g.roll_off = 0.45;
      g.width_m = 0.6 * d.stance_width_m;
      g.bob_m = 0.06 * d.hip_height_m;
      g.running = true;
      break;
    case ActionKind::kSidestep: {
      g.width_m = 1.7 * d.stance_width_m;
      // The feet must not cross: the gap shrinks by half a stride at the closing step.
      g.cycle_s = std::clamp(1.3 * g.width_m / v, 0.6 * root_size, 1.1 * root_size);
      g.duty = 0.65;
      g.lift_m = 0.06 * leg;
      g.roll_on = g.roll_off = 0;
      g.toe_out_rad = 0.12;
      g.bob_m = 0.015 * d.hip_height_m;
      break;
    }
    case ActionKind::kTurnInPlace:
    default:
      g.cycle_s = 1.0 * root_size;
      g.duty = 0.62;
      g.lift_m = 0.06 * leg;
      g.roll_on = g.roll_off = 0;
      g.width_m = d.stance_width_m;
      g.bob_m = 0.01 * d.hip_height_m;
      break;
  }
  g.stride_m = v * g.cycle_s;
  // Small people still clear the floor by a few centimetres.
  g.lift_m = std::max(g.lift_m, 0.035);
  return g;
}

Controls locomotionControls(const Dims& d, const ActionSlot& a, const BipedGait& g,
                            const RootSample& root, const std::array<FootFrame, 2>& feet,
                            double t) {
  Controls c = neutralControls(d, Posture::kStanding);
  const ActionKind kind = a.spec.kind;
  const double v = std::hypot(root.v_fwd, root.v_side);
  double cruise_f, cruise_s;
  cruiseVelocity(a.spec, &cruise_f, &cruise_s);
  const double cruise = std::max(std::hypot(cruise_f, cruise_s) * a.cruise_scale, 0.2);
  // Gait intensity: 0 standing, 1 at cruise (grows through ramps so starts and stops are gentle).
  const double k = kind == ActionKind::kTurnInPlace ? 1.0 : std::clamp(v / cruise, 0.0, 1.0);

  // Feet in the body frame: which one is ahead, and how strongly each is loaded.
  std::array<Vec3, 2> rel;
  std::array<double, 2> load;
  for (int s = 0; s < 2; ++s) {
    rel[s] = rotateY(feet[s].ankle - Vec3{root.x, 0, root.z}, -root.heading);
    load[s] = feet[s].stance ? std::sin(kPi * feet[s].stance_phase) : 0.0;
  }
  const double half_stride = std::max(0.25 * g.stride_m, 0.04 * d.leg_m);
  // +1 when the right foot is a half step ahead of the left, -1 the other way round.
  const double lead = std::clamp((rel[kRight].z - rel[kLeft].z) / (2 * half_stride), -1.3, 1.3);
  const double max_load = std::max(load[kLeft], load[kRight]);

  // Vertical motion: inverted pendulum (walk: highest at midstance) or spring-mass (run: lowest).
  double y = d.stand_pelvis_y_m;
  if (g.running) {
    y -= (0.035 * d.leg_m + g.bob_m * max_load) * k;
  } else {
    y -= (0.012 * d.leg_m + g.bob_m * (1.0 - max_load)) * k;
  }
  // Lateral sway over the loaded foot; leaning into turns (tan = v * omega / g).
  const double sway = (g.running ? 0.008 : 0.02) * d.size;
  double x = sway * (load[kLeft] - load[kRight]) * k;
  const double turn_lean = std::clamp(std::atan(v * root.yaw_rate / kGravityMps2), -0.35, 0.35);
  x += 0.35 * std::sin(turn_lean) * d.stand_pelvis_y_m;
  c.pelvis_offset = {x, y, 0};
  // Pelvic drop on the swing side, countered by the trunk.
  c.pelvis_lean = -0.06 * (load[kLeft] - load[kRight]) * k + 0.4 * turn_lean;
  c.spine_lean = 0.06 * (load[kLeft] - load[kRight]) * k + 0.3 * turn_lean;
  // Pelvis turns with the forward leg; the shoulders counter-rotate.
  const double pelvis_rot = (g.running ? 0.12 : 0.08) * k;
  c.pelvis_yaw = pelvis_rot * lead;
  c.spine_yaw = -1.6 * c.pelvis_yaw;
  c.head_yaw = -(c.pelvis_yaw + c.spine_yaw);  // gaze stays on the path

  double lean_fwd = g.running ? 0.08 + 0.018 * v : 0.04 + 0.03 * v;
  if (kind == ActionKind::kWalkBackward) lean_fwd = -0.04;
  if (kind == ActionKind::kSidestep || kind == ActionKind::kTurnInPlace) lean_fwd = 0.04;
  // Personal style, drawn once per action: more or less upright, bigger or smaller arm swing.
  const double style_lean = 0.06 * (a.var[6] - 0.5);
  const double style_arms = 0.8 + 0.4 * a.var[5];
  c.spine_pitch = lean_fwd + style_lean;
  c.head_pitch = -0.6 * lean_fwd;

  for (int s = 0; s < 2; ++s) {
    // Each arm swings with the opposite leg: the left arm goes forward when the right foot does.
    const double opp = s == kLeft ? lead : -lead;
    switch (kind) {
      case ActionKind::kTrot:
      case ActionKind::kRun:
      case ActionKind::kGallop: {
        const double amp = (0.45 + 0.04 * v) * k * style_arms;
        armFromAngles(d, s, 0.1 + amp * opp, 0.12, 1.2 + 0.35 * k + 0.2 * opp * k, &c);
        break;
      }
      case ActionKind::kSkip:
        armFromAngles(d, s, 0.2 + 0.8 * opp * k, 0.15, 1.0 + 0.3 * std::max(0.0, opp), &c);
        break;
      case ActionKind::kHop: {
        // Arms out for balance, pumping up as the hop leg pushes off.
        const int hop_foot = a.spec.side == Side::kRight ? kRight : kLeft;
        const double pump = 0.35 * (1.0 - load[hop_foot]);
        armFromAngles(d, s, 0.25 + pump, 0.45, 0.9, &c);
        c.pelvis_offset.x = (hop_foot == kLeft ? 1 : -1) * 0.6 * std::abs(d.hip_offset[0].x);
        c.pelvis_lean = (hop_foot == kLeft ? 0.06 : -0.06);
        break;
      }
      case ActionKind::kSidestep:
        armFromAngles(d, s, 0.1, 0.2 + 0.1 * load[1 - s], 0.5, &c);
        break;
      default: {
        // Toddlers keep the arms out and up for balance ("high guard") and swing them less.
        const double tod = toddlerness(d);
        const double speed_k = std::clamp(v / std::max(d.walk_mps, 0.3), 0.3, 1.5);
        const double amp = (0.18 + 0.16 * speed_k) * k * (1.0 - 0.6 * tod) * style_arms;
        armFromAngles(d, s, 0.04 + amp * opp, 0.1 + 0.35 * tod,
                      0.25 + 0.7 * tod + 0.25 * std::max(0.0, opp) * k, &c);
        break;
      }
    }
  }
  return c;
}

}  // namespace xmogen::biped
