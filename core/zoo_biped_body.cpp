// Biped body: measurements, root track, foot evaluation, control blending and the pose solver.
#include <algorithm>
#include <cmath>

#include "core/ik.h"
#include "core/zoo_biped_internal.h"

namespace xmogen::biped {

double keyframes(const double* times, const double* values, int n, double t) {
  if (t <= times[0]) return values[0];
  for (int i = 1; i < n; ++i) {
    if (t <= times[i]) {
      const double span = times[i] - times[i - 1];
      const double u = span > 0 ? (t - times[i - 1]) / span : 1.0;
      return lerpD(values[i - 1], values[i], smoothstep(u));
    }
  }
  return values[n - 1];
}

Dims makeDims(const Species& species) {
  Dims d;
  d.bones = species.bones;
  const auto& rest = restDirections(BodyPlan::kBiped);
  const BoneLengths& b = species.bones;
  d.thigh_m = b[kLeftKnee - 1];
  d.shank_m = b[kLeftAnkle - 1];
  d.leg_m = d.thigh_m + d.shank_m;
  d.foot_m = b[kLeftFoot - 1];
  d.foot_flat_dir = rest[kLeftFoot - 1];
  // The toe joint rests on the floor with the foot flat, so the ankle sits this high.
  d.ankle_height_m = -d.foot_flat_dir.y * d.foot_m;
  for (int s = 0; s < 2; ++s) {
    const int hip = s == kLeft ? kLeftHip : kRightHip;
    const int collar = s == kLeft ? kLeftCollar : kRightCollar;
    const int shoulder = s == kLeft ? kLeftShoulder : kRightShoulder;
    d.hip_offset[s] = rest[hip - 1] * b[hip - 1];
    d.shoulder_in_chest[s] =
        rest[collar - 1] * b[collar - 1] + rest[shoulder - 1] * b[shoulder - 1];
  }
  d.upper_arm_m = b[kLeftElbow - 1];
  d.forearm_m = b[kLeftWrist - 1];
  d.arm_m = d.upper_arm_m + d.forearm_m;
  d.size = d.leg_m / 0.859;
  // Knees 8 degrees short of straight: a relaxed stance that leaves room for the walk's bob.
  d.stand_pelvis_y_m = d.ankle_height_m + 0.99 * d.leg_m - d.hip_offset[kLeft].y;
  // Seated on the floor the hip joints are ~9.5 cm (adult) above the seat; the pelvis frame is
  // tilted back, which shortens the pelvis -> hip drop a little.
  d.seat_pelvis_y_m = 0.095 * d.size - 0.94 * d.hip_offset[kLeft].y;
  d.lie_pelvis_y_m = 0.11 * d.size;
  d.sit_back_m = 0.62 * d.leg_m;
  const auto rest_pose = restPose(BodyPlan::kBiped, b);
  for (const Vec3& p : rest_pose) d.stature_m = std::max(d.stature_m, p.y);
  d.stance_width_m = 2.0 * std::abs(d.hip_offset[kLeft].x) * 0.95;
  d.hip_height_m = species.hip_height_m > 0 ? species.hip_height_m : d.leg_m + d.ankle_height_m;
  d.walk_mps = species.gait.walk_speed_mps;
  d.jog_mps = species.gait.trot_speed_mps;
  d.top_mps = species.gait.top_speed_mps;
  return d;
}

// ---------------------------------------------------------------- root track

void RootTrack::reset(double t_begin_s, double t_end_s) {
  t_begin_ = t_begin_s;
  const int n = static_cast<int>(std::ceil((t_end_s - t_begin_s) / step_s_)) + 2;
  s_.assign(n, RootSample{});
}

int RootTrack::indexOf(double t) const {
  const int i = static_cast<int>(std::lround((t - t_begin_) / step_s_));
  return std::clamp(i, 0, static_cast<int>(s_.size()) - 1);
}

RootSample RootTrack::at(double t) const {
  const double f = (t - t_begin_) / step_s_;
  const int n = static_cast<int>(s_.size());
  if (!(f > 0)) return s_[0];  // also catches NaN
  if (f >= n - 1) return s_[n - 1];
  const int i = static_cast<int>(f);
  const double u = f - i;
  const RootSample& a = s_[i];
  const RootSample& b = s_[i + 1];
  RootSample r;
  r.x = lerpD(a.x, b.x, u);
  r.z = lerpD(a.z, b.z, u);
  r.heading = lerpD(a.heading, b.heading, u);  // headings are unwrapped along the track
  r.v_fwd = lerpD(a.v_fwd, b.v_fwd, u);
  r.v_side = lerpD(a.v_side, b.v_side, u);
  r.yaw_rate = lerpD(a.yaw_rate, b.yaw_rate, u);
  return r;
}

// ---------------------------------------------------------------- feet

Vec3 footDirection(const Dims& d, double yaw, double pitch) {
  return rotateY(rotX(-pitch) * d.foot_flat_dir, yaw);
}

namespace {

// Foot pose while planted on contact c at time t (rolls about the ankle or the toe).
void stancePose(const Dims& d, const Contact& c, double t, Vec3* ankle, Vec3* dir, double* pitch) {
  const double dur = c.t_off - c.t_on;
  const double ron = std::min(c.roll_on_s, 0.45 * dur);
  const double roff = std::min(c.roll_off_s, 0.45 * dur);
  double p = 0;
  if (ron > 0 && t - c.t_on < ron) {
    p = c.pitch_on * (1.0 - smoothstep((t - c.t_on) / ron));
  } else if (roff > 0 && c.t_off - t < roff) {
    p = c.pitch_off * smoothstep(1.0 - (c.t_off - t) / roff);
  }
  *pitch = p;
  *dir = footDirection(d, c.yaw, p);
  if (p >= 0) {
    *ankle = c.ankle;  // heel strike / toes up: the ankle is the pivot
  } else {
    const Vec3 toe = c.ankle + footDirection(d, c.yaw, 0) * d.foot_m;
    *ankle = toe - *dir * d.foot_m;  // heel up: the toe is the pivot
  }
}

Vec3 bodyToWorldAt(const RootSample& r, const Vec3& local) {
  return rotateY(local, r.heading) + Vec3{r.x, 0, r.z};
}
Vec3 worldToBodyAt(const RootSample& r, const Vec3& world) {
  return rotateY(world - Vec3{r.x, 0, r.z}, -r.heading);
}

}  // namespace

FootFrame evalFoot(const Dims& d, const std::vector<Contact>& contacts, const RootTrack& root,
                   int foot, double t, size_t* cursor) {
  FootFrame f;
  size_t k = *cursor;
  while (k + 1 < contacts.size() && contacts[k + 1].t_on <= t) ++k;
  *cursor = k;
  const Contact& c = contacts[k];
  double pitch = 0;
  if (t <= c.t_off || k + 1 >= contacts.size() || t < c.t_on) {
    stancePose(d, c, std::min(std::max(t, c.t_on), c.t_off), &f.ankle, &f.dir, &pitch);
    f.yaw = c.yaw;
    f.stance = true;
    f.stance_phase = std::isfinite(c.t_on) && std::isfinite(c.t_off)
                         ? std::clamp((t - c.t_on) / (c.t_off - c.t_on), 0.0, 1.0)
                         : 0.5;
    return f;
  }
  const Contact& n = contacts[k + 1];
  const double span = n.t_on - c.t_off;
  const double u = std::clamp((t - c.t_off) / span, 0.0, 1.0);
  Vec3 a_ankle, a_dir, b_ankle, b_dir;
  double a_pitch, b_pitch;
  stancePose(d, c, c.t_off, &a_ankle, &a_dir, &a_pitch);
  stancePose(d, n, n.t_on, &b_ankle, &b_dir, &b_pitch);
  f.stance = false;
  f.swing_phase = u;
  // The foot clears the floor before it travels and settles before it lands: horizontal
  // transfer starts late and ends early, the lift peaks early (toe clearance after toe-off).
  const double s = smoothstep((u - 0.05) / 0.85);
  Vec3 p = lerp(a_ankle, b_ankle, s);
  double yaw = lerpAngle(c.yaw, n.yaw, s);
  pitch = lerpD(a_pitch, b_pitch, s);
  switch (c.swing_after) {
    case Swing::kStep:
      p.y = lerpD(a_ankle.y, b_ankle.y, u) + c.lift_m * std::sin(kPi * std::pow(u, 0.75));
      break;
    case Swing::kTuck: {
      // The body is ballistic in flight; the feet ride with it (parabola) plus a small tuck.
      p = lerp(a_ankle, b_ankle, s);
      p.y = lerpD(a_ankle.y, b_ankle.y, u) + 4.0 * u * (1.0 - u) * c.apex_m + c.lift_m * bump(u);
      break;
    }
    case Swing::kHold: {
      // Lift the free leg behind with the knee bent; ramp in and out over ~0.22 s.
      const RootSample r = root.at(t);
      const double sx = foot == kLeft ? 1.0 : -1.0;
      const Vec3 hold_local{sx * 0.45 * d.stance_width_m, d.ankle_height_m + c.lift_m,
                            -0.22 * d.leg_m};
      const double ramp = std::min(0.22, 0.4 * span);
      const double w = smoothstep((t - c.t_off) / ramp) * smoothstep((n.t_on - t) / ramp);
      // Horizontally the foot leaves the floor point a little after lifting and is over its
      // landing point a little before touching down, so it never drags along the floor.
      const double margin = 0.25 * ramp;
      const double w_h = smoothstep((t - c.t_off - margin) / (ramp - margin)) *
                         smoothstep((n.t_on - t - margin) / (ramp - margin));
      const Vec3 ground_path{
          p.x, lerpD(a_ankle.y, b_ankle.y, u) + 0.3 * c.lift_m * std::sin(kPi * u), p.z};
      const Vec3 held = bodyToWorldAt(r, hold_local);
      p = {lerpD(ground_path.x, held.x, w_h), lerpD(ground_path.y, held.y, w),
           lerpD(ground_path.z, held.z, w_h)};
      yaw = lerpAngle(yaw, r.heading + sx * 0.1, w);
      pitch = lerpD(pitch, -0.45, w);
      break;
    }
    case Swing::kKick: {
      // Key poses in the body frame of the moment: chamber (knee up), full extension forward,
      // chamber again, then down onto the next contact.
      const RootSample r = root.at(t);
      const double sx = foot == kLeft ? 1.0 : -1.0;
      const Vec3 a_loc = worldToBodyAt(r, a_ankle), b_loc = worldToBodyAt(r, b_ankle);
      const double hx = std::abs(d.hip_offset[kLeft].x);
      const Vec3 chamber{sx * hx, d.ankle_height_m + 0.42 * d.leg_m, 0.25 * d.leg_m};
      const Vec3 extend{sx * 0.5 * hx, d.ankle_height_m + 0.63 * d.leg_m, 0.9 * d.leg_m};
      // The foot first rises straight up off the floor and finally comes straight down onto it.
      const Vec3 up{0, 0.08 * d.leg_m, 0};
      const double kt[7] = {0.0, 0.1, 0.32, 0.5, 0.66, 0.9, 1.0};
      const Vec3 kp[7] = {a_loc, a_loc + up, chamber, extend, chamber, b_loc + up, b_loc};
      double xs[7], ys[7], zs[7];
      for (int i = 0; i < 7; ++i) {
        xs[i] = kp[i].x;
        ys[i] = kp[i].y;
        zs[i] = kp[i].z;
      }
      p = bodyToWorldAt(
          r, {keyframes(kt, xs, 7, u), keyframes(kt, ys, 7, u), keyframes(kt, zs, 7, u)});
      const double kpitch[7] = {a_pitch, a_pitch, -0.6, -0.15, -0.6, b_pitch, b_pitch};
      pitch = keyframes(kt, kpitch, 7, u);
      break;
    }
  }
  f.ankle = p;
  f.yaw = yaw;
  f.dir = footDirection(d, yaw, pitch);
  return f;
}

void pushContact(std::vector<Contact>* list, const Contact& c, double swing_s, Swing style,
                 double lift_m) {
  if (!list->empty()) {
    Contact& p = list->back();
    const double lift_off = c.t_on - swing_s;
    // Only a contact that was still open (or would end too late) is closed here and given the
    // new swing style; a contact that already ended keeps the style its own gait gave it.
    if (p.t_off > lift_off + 1e-9) {
      // Keep a minimum stance, and always leave some swing time before the new touchdown.
      p.t_off = std::max(lift_off, p.t_on + 0.08);
      if (p.t_off > c.t_on - 0.04) p.t_off = 0.5 * (std::max(p.t_on, c.t_on - 0.5) + c.t_on);
      p.swing_after = style;
      p.lift_m = lift_m;
    }
  }
  list->push_back(c);
}

Contact standingContact(const Dims& d, int foot, const Vec3& ground, double heading) {
  const double sx = foot == kLeft ? 1.0 : -1.0;
  Contact c;
  c.ankle = ground + rotateY({sx * 0.5 * d.stance_width_m, d.ankle_height_m, 0}, heading);
  c.ankle.y = d.ankle_height_m;
  c.yaw = heading + sx * 0.1;  // a little toe-out
  return c;
}

// ---------------------------------------------------------------- controls

Controls blend(const Controls& a, const Controls& b, double w) {
  Controls c;
  c.pelvis_offset = lerp(a.pelvis_offset, b.pelvis_offset, w);
  c.pelvis_yaw = lerpD(a.pelvis_yaw, b.pelvis_yaw, w);
  c.pelvis_pitch = lerpD(a.pelvis_pitch, b.pelvis_pitch, w);
  c.pelvis_lean = lerpD(a.pelvis_lean, b.pelvis_lean, w);
  c.spine_yaw = lerpD(a.spine_yaw, b.spine_yaw, w);
  c.spine_pitch = lerpD(a.spine_pitch, b.spine_pitch, w);
  c.spine_lean = lerpD(a.spine_lean, b.spine_lean, w);
  c.head_yaw = lerpD(a.head_yaw, b.head_yaw, w);
  c.head_pitch = lerpD(a.head_pitch, b.head_pitch, w);
  c.head_lean = lerpD(a.head_lean, b.head_lean, w);
  for (int s = 0; s < 2; ++s) {
    c.wrist[s] = lerp(a.wrist[s], b.wrist[s], w);
    c.elbow[s] = lerp(a.elbow[s], b.elbow[s], w);
  }
  return c;
}

void armFromAngles(const Dims& d, int side, double swing_fwd, double abduct, double elbow_flex,
                   Controls* c) {
  const double sx = side == kLeft ? 1.0 : -1.0;
  const Mat3 r = rotX(-swing_fwd) * rotZ(sx * abduct);
  const Vec3 upper = r * Vec3{0, -1, 0};
  const Vec3 hinge = r * Vec3{1, 0, 0};
  const Vec3 fore = rotateAbout(upper, hinge, -elbow_flex);
  const Vec3 elbow = upper * d.upper_arm_m;
  const Vec3 wrist = elbow + fore * d.forearm_m;
  c->wrist[side] = d.shoulder_in_chest[side] + wrist;
  const Vec3 axis = wrist.normalized();
  Vec3 pole = elbow - axis * dot(elbow, axis);
  if (pole.norm() < 1e-4 * d.arm_m) pole = r * Vec3{sx * 0.3, 0, -1};  // straight arm
  c->elbow[side] = pole.normalized();
}

void armToward(const Dims& d, int side, const Vec3& rel, const Vec3& pole, Controls* c) {
  const double sx = side == kLeft ? 1.0 : -1.0;
  c->wrist[side] = d.shoulder_in_chest[side] + Vec3{sx * rel.x, rel.y, rel.z};
  c->elbow[side] = Vec3{sx * pole.x, pole.y, pole.z}.normalized();
}

void chestFrame(const Dims& d, const Controls& c, Mat3* r_chest, Vec3* spine3) {
  const auto& rest = restDirections(BodyPlan::kBiped);
  const Mat3 r_pel = yawPitchRoll(c.pelvis_yaw, c.pelvis_pitch, c.pelvis_lean);
  Vec3 p = c.pelvis_offset;
  Mat3 r = r_pel;
  const int chain[3] = {kSpine1, kSpine2, kSpine3};
  for (int k = 0; k < 3; ++k) {
    const double f = (k + 1) / 3.0;
    r = r_pel * yawPitchRoll(c.spine_yaw * f, c.spine_pitch * f, c.spine_lean * f);
    p += r * rest[chain[k] - 1] * d.bones[chain[k] - 1];
  }
  *r_chest = r;
  *spine3 = p;
}

Vec3 bodyPointToWrist(const Dims& d, const Controls& c, const Vec3& body_point) {
  Mat3 r;
  Vec3 s3;
  chestFrame(d, c, &r, &s3);
  return r.transposeTimes(body_point - s3);
}

Controls neutralControls(const Dims& d, Posture posture) {
  Controls c;
  switch (posture) {
    case Posture::kStanding:
      c.pelvis_offset = {0, d.stand_pelvis_y_m, 0};
      c.spine_pitch = 0.04;
      c.head_pitch = -0.02;
      armFromAngles(d, kLeft, 0.04, 0.1, 0.2, &c);
      armFromAngles(d, kRight, 0.04, 0.1, 0.2, &c);
      break;
    case Posture::kSeated: {
      // Seated on the floor, knees up, trunk leaning back a little, forearms resting on the knees.
      c.pelvis_offset = {0, d.seat_pelvis_y_m, -d.sit_back_m};
      c.pelvis_pitch = -0.3;
      c.spine_pitch = 0.12;
      c.head_pitch = 0.1;
      for (int s = 0; s < 2; ++s) {
        const double sx = s == kLeft ? 1.0 : -1.0;
        const Vec3 knee_front{sx * 0.55 * d.stance_width_m, 0.42 * d.leg_m + d.ankle_height_m,
                              -0.42 * d.sit_back_m};
        c.wrist[s] = bodyPointToWrist(d, c, knee_front);
        c.elbow[s] = Vec3{sx * 0.6, -0.5, -0.6}.normalized();
      }
      break;
    }
    case Posture::kLying: {
      // On the back, knees up, arms along the body on the floor, chin slightly tucked.
      c.pelvis_offset = {0, d.lie_pelvis_y_m, -d.sit_back_m};
      c.pelvis_pitch = -1.2;
      c.spine_pitch = -0.37;
      c.head_pitch = 0.3;
      Mat3 r;
      Vec3 s3;
      chestFrame(d, c, &r, &s3);
      for (int s = 0; s < 2; ++s) {
        const double sx = s == kLeft ? 1.0 : -1.0;
        const Vec3 shoulder = s3 + r * d.shoulder_in_chest[s];
        const double reach = 0.96 * d.arm_m;
        const double dy = shoulder.y - 0.05 * d.size;
        const double dx = 0.12 * d.size;
        const double dz = std::sqrt(std::max(0.0, reach * reach - dy * dy - dx * dx));
        const Vec3 on_floor = shoulder + Vec3{sx * dx, -dy, dz};
        c.wrist[s] = r.transposeTimes(on_floor - s3);
        c.elbow[s] = Vec3{sx * 1.0, -0.3, 0}.normalized();
      }
      break;
    }
  }
  return c;
}

// ---------------------------------------------------------------- the pose solver

void solvePose(const Dims& d, const RootSample& root, const Controls& c,
               const std::array<FootFrame, 2>& feet, Pose* out) {
  Pose& p = *out;
  const auto& rest = restDirections(BodyPlan::kBiped);
  const BoneLengths& b = d.bones;
  const Mat3 r_body = rotY(root.heading);
  Vec3 pelvis = Vec3{root.x, 0, root.z} + r_body * c.pelvis_offset;
  const Mat3 r_pel = r_body * yawPitchRoll(c.pelvis_yaw, c.pelvis_pitch, c.pelvis_lean);

  // Lower the body where a leg cannot reach its target: planted feet never get dragged.
  const double reach = 0.9995 * d.leg_m;
  double drop = 0;
  for (int s = 0; s < 2; ++s) {
    const Vec3 hip = pelvis + r_pel * d.hip_offset[s];
    const Vec3 dv = hip - feet[s].ankle;
    if (dv.squaredNorm() <= reach * reach) continue;
    const double horiz2 = dv.x * dv.x + dv.z * dv.z;
    const double y_max = horiz2 < reach * reach ? std::sqrt(reach * reach - horiz2) : 0.0;
    // A swinging foot out of reach only bends the body a little; a planted one decides.
    drop = std::max(drop, feet[s].stance ? dv.y - y_max : std::min(dv.y - y_max, 0.08 * d.leg_m));
  }
  pelvis.y -= drop;
  p[kPelvis] = pelvis;
  placeBone(p, b, kLeftHip, r_pel * rest[kLeftHip - 1]);
  placeBone(p, b, kRightHip, r_pel * rest[kRightHip - 1]);
  for (int j : {kTail1, kTail2, kTail3}) placeBone(p, b, j, r_pel * rest[j - 1]);

  const int chain[3] = {kSpine1, kSpine2, kSpine3};
  Mat3 r = r_pel;
  for (int k = 0; k < 3; ++k) {
    const double f = (k + 1) / 3.0;
    r = r_pel * yawPitchRoll(c.spine_yaw * f, c.spine_pitch * f, c.spine_lean * f);
    placeBone(p, b, chain[k], r * rest[chain[k] - 1]);
  }
  const Mat3 r_chest = r;
  placeBone(p, b, kNeck, r_chest * rest[kNeck - 1]);
  const Mat3 r_head = r_chest * yawPitchRoll(c.head_yaw, c.head_pitch, c.head_lean);
  placeBone(p, b, kHead, r_head * rest[kHead - 1]);
  for (int s = 0; s < 2; ++s) {
    const int collar = s == kLeft ? kLeftCollar : kRightCollar;
    const int shoulder = s == kLeft ? kLeftShoulder : kRightShoulder;
    const int elbow = s == kLeft ? kLeftElbow : kRightElbow;
    const int wrist = s == kLeft ? kLeftWrist : kRightWrist;
    placeBone(p, b, collar, r_chest * rest[collar - 1]);
    placeBone(p, b, shoulder, r_chest * rest[shoulder - 1]);
    const Vec3 target = p[kSpine3] + r_chest * c.wrist[s];
    const TwoBoneResult arm =
        solveTwoBone(p[shoulder], d.upper_arm_m, d.forearm_m, target, r_chest * c.elbow[s]);
    placeBone(p, b, elbow, arm.mid - p[shoulder]);
    placeBone(p, b, wrist, arm.end - p[elbow]);
  }
  for (int s = 0; s < 2; ++s) {
    const int hip = s == kLeft ? kLeftHip : kRightHip;
    const int knee = s == kLeft ? kLeftKnee : kRightKnee;
    const int ankle = s == kLeft ? kLeftAnkle : kRightAnkle;
    const int toe = s == kLeft ? kLeftFoot : kRightFoot;
    const double sx = s == kLeft ? 1.0 : -1.0;
    // Knees bend forward over the foot, a little outward; the upward part only matters when the
    // leg points forward (seated with the knees up, kicks), where "forward" lies along the leg.
    const Vec3 pole = rotateY({sx * 0.12, 0.6, 1}, feet[s].yaw);
    const TwoBoneResult leg = solveTwoBone(p[hip], d.thigh_m, d.shank_m, feet[s].ankle, pole);
    placeBone(p, b, knee, leg.mid - p[hip]);
    placeBone(p, b, ankle, leg.end - p[knee]);
    placeBone(p, b, toe, feet[s].dir);
  }
}

}  // namespace xmogen::biped
