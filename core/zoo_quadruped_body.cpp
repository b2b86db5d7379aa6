// Standing geometry of a quadruped species and the per-frame pose builder.
//
// The pose is built in the anchor frame (x left, y up, z forward; the anchor is the ground point
// under mid-trunk that the root path follows) and rotated into the world at the end. Trunk, neck,
// head and tail are chains of parent + unit direction * bone length; legs are two-bone IK toward
// the foot targets (hind: the metatarsus direction is chosen first, then hip -> stifle -> hock;
// fore: shoulder -> elbow -> foot). Bone lengths are therefore exact in every frame.
#include <algorithm>
#include <cmath>

#include "core/ik.h"
#include "core/zoo_quadruped_internal.h"

namespace xmogen::quad {

namespace {

constexpr double kFloorClear_m = 0.004;  // keep every joint this far above the floor

double bone(const BoneLengths& b, int joint) { return b[joint - 1]; }

// Orthonormal frame: x left, y up, z forward of a body part.
struct Frame {
  Vec3 x, y, z;
  Vec3 apply(const Vec3& v) const { return x * v.x + y * v.y + z * v.z; }
};

// Frame whose forward axis is `fwd`, rolled by `roll_rad` (positive = left side down).
Frame frameFor(const Vec3& fwd, double roll_rad) {
  Frame f;
  f.z = fwd.normalized();
  Vec3 x = cross(Vec3{0, 1, 0}, f.z);
  if (x.norm() < 1e-9) x = Vec3{1, 0, 0};
  f.x = rotateAbout(x.normalized(), f.z, -roll_rad);
  f.y = cross(f.z, f.x);
  return f;
}

Vec3 dirFromAngles(double yaw_rad, double elev_rad) {
  return {std::sin(yaw_rad) * std::cos(elev_rad), std::sin(elev_rad),
          std::cos(yaw_rad) * std::cos(elev_rad)};
}

// Places `joint` from its parent along `dir`, flattening the direction just enough that the joint
// stays above the floor (tails and heads rest on the ground instead of passing through it).
void placeAboveFloor(Pose& pose, const BoneLengths& bones, int joint, Vec3 dir,
                     double floor_m = kFloorClear_m) {
  const double len = bones[joint - 1];
  const Vec3& from = pose[parentOf(joint)];
  dir = dir.normalized();
  if (len > 0 && from.y + dir.y * len < floor_m - 1e-9) {
    const double dy = std::clamp((floor_m - from.y) / len, -1.0, 1.0);
    Vec3 flat{dir.x, 0, dir.z};
    if (flat.norm() < 1e-9) flat = Vec3{0, 0, -1};
    flat = flat.normalized() * std::sqrt(std::max(0.0, 1.0 - dy * dy));
    dir = Vec3{flat.x, dy, flat.z};
  }
  placeBone(pose, bones, joint, dir);
}

// Two-bone IK whose middle joint is swung about the root->end axis (knee or elbow turned out)
// when the preferred bend would put it under the floor, as animals splay the elbows when lying.
TwoBoneResult solveLeg(const Vec3& root, double upper, double lower, const Vec3& target,
                       const Vec3& pole, double side) {
  TwoBoneResult r = solveTwoBone(root, upper, lower, target, pole);
  if (r.mid.y >= kFloorClear_m) return r;
  const Vec3 axis = (r.end - root).normalized();
  const Vec3 c = root + axis * dot(r.mid - root, axis);
  const double h = (r.mid - c).norm();
  if (h < 1e-9) return r;
  const Vec3 u = (r.mid - c) / h;
  const Vec3 w = cross(axis, u);
  // y(beta) = c.y + h (cos(beta) u.y + sin(beta) w.y); find the smallest |beta| reaching ymin.
  const double k = (kFloorClear_m - c.y) / h;
  const double amp = std::hypot(u.y, w.y);
  const double phi = std::atan2(w.y, u.y);
  double beta = phi;
  if (amp > 1e-9 && std::abs(k / amp) <= 1.0) {
    // Of the two rotations that lift the joint to the floor, take the one that turns it out
    // to the animal's side (a consistent choice: no flipping between frames).
    const double d = std::acos(k / amp);
    const double b1 = wrapAngle(phi - d), b2 = wrapAngle(phi + d);
    const double x1 = (u * std::cos(b1) + w * std::sin(b1)).x * side;
    const double x2 = (u * std::cos(b2) + w * std::sin(b2)).x * side;
    beta = x1 > x2 ? b1 : b2;
  }
  r.mid = c + (u * std::cos(beta) + w * std::sin(beta)) * h;
  if (r.mid.y < kFloorClear_m) {
    // No bend keeps the joint up (a long femur folded under a low hip in mid-transition):
    // put the joint on the floor line at bone length from the root, the end then hangs off it.
    Vec3 horiz{r.mid.x - root.x, 0, r.mid.z - root.z};
    if (horiz.norm() < 1e-9) horiz = Vec3{0, 0, 1};
    const double drop = std::clamp(root.y - kFloorClear_m, 0.0, upper);
    r.mid = root + horiz.normalized() * std::sqrt(upper * upper - drop * drop) + Vec3{0, -drop, 0};
    Vec3 d = target - r.mid;
    if (d.norm() < 1e-9) d = Vec3{0, -1, 0};
    r.end = r.mid + d.normalized() * lower;
    if (r.end.y < 0) {
      const double dy = std::clamp(-r.mid.y / lower, -1.0, 1.0);
      Vec3 flat{d.x, 0, d.z};
      if (flat.norm() < 1e-9) flat = Vec3{0, 0, 1};
      r.end = r.mid + flat.normalized() * (lower * std::sqrt(1 - dy * dy)) + Vec3{0, dy * lower, 0};
    }
    r.reached = false;
  }
  return r;
}

// Trunk joints for a set of parameters, in the anchor frame.
struct Trunk {
  Frame pelvis_frame, withers_frame;
  double yaw_withers = 0, pitch_total = 0;
};

void buildTrunk(const QuadBody& body, const BodyParams& p, Pose& pose, Trunk* t) {
  const BoneLengths& b = body.bones;
  pose[kPelvis] = Vec3{0, body.pelvis_y_m + p[kPelvisDy], -body.pivot_m + p[kRootDz]};
  const double pitch = body.pitch0_rad + p[kPitch];
  const int spine[3] = {kSpine1, kSpine2, kSpine3};
  Vec3 dirs[3];
  for (int k = 0; k < 3; ++k) {
    const double elev = pitch + p[kFlex] * (1 - k);
    const double yaw = p[kBend] * (2 * k + 1) / 6.0;
    dirs[k] = dirFromAngles(yaw, elev);
    placeBone(pose, b, spine[k], dirs[k]);
  }
  t->pitch_total = pitch;
  t->yaw_withers = p[kBend] * 5.0 / 6.0;
  t->pelvis_frame = frameFor(dirs[0], p[kRoll]);
  t->withers_frame = frameFor(dirs[2], p[kRoll]);
  // Hips: lateral and a little down from the pelvis, in the pelvis frame.
  placeBone(pose, b, kLeftHip, t->pelvis_frame.apply({0.95, -0.3, 0}));
  placeBone(pose, b, kRightHip, t->pelvis_frame.apply({-0.95, -0.3, 0}));
  // Top of the scapulae beside and below the withers.
  placeBone(pose, b, kLeftCollar, t->withers_frame.apply({0.5, -0.87, 0.05}));
  placeBone(pose, b, kRightCollar, t->withers_frame.apply({-0.5, -0.87, 0.05}));
}

// Scapula direction in the withers frame: down and forward, swung back by `swing_rad`.
Vec3 scapulaDir(const Trunk& t, double swing_rad) {
  const double gamma = std::atan2(0.53, 0.85) - swing_rad;
  return t.withers_frame.apply({0, -std::cos(gamma), std::sin(gamma)});
}

void placeShoulders(const QuadBody& body, const Trunk& t, Pose& pose, double swing_l,
                    double swing_r) {
  placeBone(pose, body.bones, kLeftShoulder, scapulaDir(t, swing_l));
  placeBone(pose, body.bones, kRightShoulder, scapulaDir(t, swing_r));
}

// Height of the shoulder joint above the floor for a pelvis height and trunk pitch.
Vec3 shoulderAt(const QuadBody& body, double pelvis_y, double pitch) {
  QuadBody tmp = body;
  tmp.pelvis_y_m = pelvis_y;
  tmp.pitch0_rad = pitch;
  tmp.pivot_m = 0;
  BodyParams p{};
  Pose pose{};
  Trunk t;
  buildTrunk(tmp, p, pose, &t);
  placeShoulders(tmp, t, pose, 0, 0);
  return pose[kLeftShoulder];
}

// Trunk pitch that puts the shoulder joint at `target_y` for a pelvis height (bisection, once
// per clip; the shoulder height rises monotonically with pitch).
double pitchForShoulder(const QuadBody& body, double pelvis_y, double target_y, double lo,
                        double hi) {
  if (shoulderAt(body, pelvis_y, hi).y <= target_y) return hi;
  if (shoulderAt(body, pelvis_y, lo).y >= target_y) return lo;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (shoulderAt(body, pelvis_y, mid).y < target_y ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// How far ahead of the hip the hind foot goes when the leg folds under a hip at `hip_y`: the
// stifle comes forward to half the hip height, the tibia runs back down to the hock near the
// floor and the metatarsus lies forward at `meta_tilt` from vertical. This keeps the stifle
// above the floor even for legs much longer than the folded hip height (elephants).
double foldedFootAhead(double femur, double tibia, double meta, double hip_y, double meta_tilt) {
  const double knee_y = 0.5 * hip_y;
  const double hock_y = meta * std::cos(meta_tilt);
  const double knee_dz = std::sqrt(std::max(0.0, femur * femur - std::pow(hip_y - knee_y, 2)));
  const double drop = std::min(tibia, std::max(0.0, knee_y - hock_y));
  const double hock_dz = knee_dz - std::sqrt(std::max(0.0, tibia * tibia - drop * drop));
  // A margin of 15% of the femur keeps the folded stifle clear when the foot lands a little
  // off its ideal place.
  return hock_dz + meta * std::sin(meta_tilt) + 0.15 * femur;
}

}  // namespace

QuadBody deriveBody(const Species& species) {
  QuadBody body;
  body.bones = species.bones;
  const BoneLengths& b = body.bones;
  body.sprawler = isSprawler(species);
  body.hopper = isHopper(species);
  const double femur = bone(b, kLeftKnee), tibia = bone(b, kLeftAnkle), meta = bone(b, kLeftFoot);
  const double humerus = bone(b, kLeftElbow), forearm = bone(b, kLeftWrist);
  body.hind_leg_m = femur + tibia + meta;
  body.fore_leg_m = humerus + forearm;
  body.trunk_m = bone(b, kSpine1) + bone(b, kSpine2) + bone(b, kSpine3);
  body.hip_height_m = species.hip_height_m > 0 ? species.hip_height_m : 0.9 * body.hind_leg_m;
  body.scale_m = body.hip_height_m;

  // Hind leg: stifle-hock segment extended to 92% of its reach, metatarsus tilted so that the
  // hip sits at the species' hip height (crouched rodents and kangaroos get a flat metatarsus).
  const double ft = femur + tibia;
  const double ratio_lo = body.sprawler ? 0.55 : 0.45, ratio_hi = body.sprawler ? 0.72 : 0.95;
  double hip_y =
      std::clamp(body.hip_height_m, ratio_lo * body.hind_leg_m, ratio_hi * body.hind_leg_m);
  // Standing legs keep some flexion in reserve: stance sweep needs the extra reach.
  double ext = (body.sprawler ? 0.78 : 0.88) * ft;
  double c = (hip_y - ext) / std::max(meta, 1e-6);
  double alpha;
  if (c > std::cos(degToRad(8))) {
    alpha = degToRad(8);
  } else if (c < std::cos(degToRad(78))) {
    alpha = degToRad(78);
    ext = std::max(0.55 * ft, hip_y - meta * std::cos(alpha));
  } else {
    alpha = std::acos(c);
  }
  hip_y = ext + meta * std::cos(alpha);
  body.meta_tilt0_rad = alpha;
  const double hip_drop = 0.3 / std::hypot(0.95, 0.3) * bone(b, kLeftHip);
  body.pelvis_y_m = hip_y + hip_drop;

  // Trunk pitch that puts the fore leg at a comparable extension.
  const double fore_ext = (body.sprawler ? 0.72 : 0.88) * body.fore_leg_m;
  // (A kangaroo's short forelimbs reach the ground only with the trunk well nose-down: its
  // slow "pentapedal" stance.)
  body.pitch0_rad =
      pitchForShoulder(body, body.pelvis_y_m, fore_ext, body.hopper ? -0.9 : -0.45, 0.6);
  const Vec3 s_stand = shoulderAt(body, body.pelvis_y_m, body.pitch0_rad);
  body.pivot_m = 0.5 * s_stand.z;

  // Stance sweep at standing height; gaits may crouch for more (stanceSweep).
  body.stand_hip_y_m = hip_y;
  body.stand_shoulder_y_m = s_stand.y;
  // Sprawlers' feet are out to the side, and their spine swings the girdles sideways.
  body.side_hind_m = body.sprawler ? 0.75 * femur : 0.0;
  body.side_fore_m = body.sprawler ? 0.75 * humerus : 0.0;
  body.max_sweep_m = stanceSweep(body, 0.0);

  const double spread_h = body.sprawler ? 0.6 * femur : 0.0;
  const double spread_f = body.sprawler ? 0.6 * humerus : 0.0;
  const double hip_x = 0.95 / std::hypot(0.95, 0.3) * bone(b, kLeftHip);
  const double hind_z = -body.pivot_m + 0.5 * meta * std::sin(alpha);
  const double fore_z = s_stand.z - body.pivot_m + 0.02 * body.fore_leg_m;
  body.nominal[kLH] = Vec3{hip_x + spread_h, 0, hind_z};
  body.nominal[kRH] = Vec3{-(hip_x + spread_h), 0, hind_z};
  body.nominal[kLF] = Vec3{s_stand.x + spread_f, 0, fore_z};
  body.nominal[kRF] = Vec3{-(s_stand.x + spread_f), 0, fore_z};

  const double neck = bone(b, kNeck);
  body.neck_elev0_rad = neck > 0.8 * body.trunk_m ? degToRad(60) : degToRad(40);
  body.head_pitch0_rad = degToRad(-25);
  // Reaching the ground with the muzzle: what neck and head cannot reach from the withers is
  // made up by pitching the front down (fore legs flexing), within what the legs allow.
  {
    const double withers_y = body.pelvis_y_m + body.trunk_m * std::sin(body.pitch0_rad);
    const double deficit = withers_y - 0.98 * neck - 0.91 * bone(b, kHead) - 0.03 * body.scale_m;
    // The fore leg must stay well above its folded length (|humerus - forearm|).
    const double fold_limit = s_stand.y - 1.25 * std::abs(humerus - forearm);
    const double drop = std::clamp(deficit, 0.0, std::min(0.25 * body.fore_leg_m, fold_limit));
    body.graze_pitch_rad =
        -std::min(0.45, drop / std::max(1e-6, body.trunk_m * std::cos(body.pitch0_rad)));
  }

  // Sitting on the haunches: rump near the floor, fore legs straight and planted (the pelvis
  // rocks back under the withers), hind feet forward under the hips with the hocks on the floor.
  {
    const double y_sit = std::max(0.3 * body.pelvis_y_m, hip_drop + 0.05 * body.scale_m);
    const double pitch_sit =
        pitchForShoulder(body, y_sit, 0.92 * body.fore_leg_m, body.pitch0_rad, 1.05);
    const Vec3 s_sit = shoulderAt(body, y_sit, pitch_sit);
    const double back = s_stand.z - s_sit.z;
    BodyParams& sp = body.sit;
    sp.fill(0);
    sp[kPelvisDy] = y_sit - body.pelvis_y_m;
    sp[kRootDz] = -back;
    sp[kPitch] = pitch_sit - body.pitch0_rad;
    sp[kMetaTilt] = degToRad(80) - alpha;
    sp[kFootDz0] = sp[kFootDz1] =
        -back + foldedFootAhead(femur, tibia, meta, y_sit - hip_drop, degToRad(80)) -
        0.5 * meta * std::sin(alpha);
    sp[kNeckPitch] = 0.15;
    sp[kTailLift] = -0.3;
  }
  // Lying down (sternal): belly on the floor, fore legs folded forward, hind legs tucked.
  {
    double y_lie = std::max(0.2 * body.pelvis_y_m, hip_drop + 0.03 * body.scale_m);
    double pitch_lie = pitchForShoulder(body, y_lie, 0.32 * body.fore_leg_m, -0.35, 0.45);
    // Keep the back nearly level (at most ~9 degrees): animals with a tall scapula (ungulates)
    // lie with the rump as high as the chest allows, not sitting on it.
    if (pitch_lie > 0.15) {
      y_lie = std::min(0.6 * body.pelvis_y_m, y_lie + body.trunk_m * (std::sin(pitch_lie) - 0.15));
      pitch_lie = pitchForShoulder(body, y_lie, 0.32 * body.fore_leg_m, -0.35, 0.45);
    }
    const Vec3 s_lie = shoulderAt(body, y_lie, pitch_lie);
    BodyParams& lp = body.lie;
    lp.fill(0);
    lp[kPelvisDy] = y_lie - body.pelvis_y_m;
    lp[kPitch] = pitch_lie - body.pitch0_rad;
    lp[kMetaTilt] = degToRad(84) - alpha;
    lp[kFootDz0] = lp[kFootDz1] =
        foldedFootAhead(femur, tibia, meta, y_lie - hip_drop, degToRad(84)) -
        0.5 * meta * std::sin(alpha);
    lp[kFootDz2] = lp[kFootDz3] = (s_lie.z + 0.55 * body.fore_leg_m) - s_stand.z;
    lp[kFootSpread] = 0.1 * body.fore_leg_m;
    lp[kNeckPitch] = -0.05;
    lp[kTailLift] = -0.4;
  }
  return body;
}

double stanceSweep(const QuadBody& body, double crouch_m) {
  const double lift = 0.04 * body.hip_height_m - crouch_m;  // trunk bounce minus the crouch
  auto half = [](double reach, double y, double side) {
    return std::sqrt(std::max(0.0, reach * reach - y * y - side * side));
  };
  const double hind = half(0.97 * body.hind_leg_m, body.stand_hip_y_m + lift, body.side_hind_m);
  const double fore =
      half(0.97 * body.fore_leg_m, body.stand_shoulder_y_m + lift, body.side_fore_m);
  return std::max(0.1 * body.hip_height_m, 1.6 * std::min(hind, fore));
}

std::array<Vec3, kNumFeet> limbRoots(const QuadBody& body, const BodyParams& p,
                                     double scapula_swing_rad) {
  Pose pose{};
  Trunk t;
  buildTrunk(body, p, pose, &t);
  placeShoulders(body, t, pose, scapula_swing_rad, scapula_swing_rad);
  return {pose[kLeftHip], pose[kRightHip], pose[kLeftShoulder], pose[kRightShoulder]};
}

double legReach(const QuadBody& body, int foot) {
  return 0.97 * (isFore(foot) ? body.fore_leg_m : body.hind_leg_m);
}

Vec3 carriedFootLocal(const QuadBody& body, const BodyParams& p, int foot) {
  Pose pose{};
  Trunk t;
  buildTrunk(body, p, pose, &t);
  if (isFore(foot)) {
    placeShoulders(body, t, pose, 0, 0);
    const Vec3& s = pose[foot == kLF ? kLeftShoulder : kRightShoulder];
    // Paws tucked up under the chest (the elbow folds), as in a leap or when rearing.
    return s + t.withers_frame.apply({0, -0.45 * body.fore_leg_m, 0.08 * body.fore_leg_m});
  }
  const Vec3& h = pose[foot == kLH ? kLeftHip : kRightHip];
  return h + t.pelvis_frame.apply({0, -0.58 * body.hind_leg_m, 0.15 * body.hind_leg_m});
}

void buildPose(const QuadBody& body, const Vec3& anchor, double heading_rad, const BodyParams& p,
               const std::array<Vec3, kNumFeet>& feet, Pose& out, double* scapula_swing_rad) {
  const BoneLengths& b = body.bones;
  Pose& pose = out;
  Trunk t;
  buildTrunk(body, p, pose, &t);
  std::array<Vec3, kNumFeet> target;
  for (int f = 0; f < kNumFeet; ++f) target[f] = rotateY(feet[f] - anchor, -heading_rad);

  // Fore legs: the scapula swings with the leg (the foot behind the shoulder pulls it back).
  double swing[2];
  for (int s = 0; s < 2; ++s) {
    const Vec3 collar = pose[s == 0 ? kLeftCollar : kRightCollar];
    const Vec3& ft = target[s == 0 ? kLF : kRF];
    const double sweep = std::atan2(collar.z - ft.z, std::max(1e-6, collar.y - ft.y));
    // A long scapula (the table gives kangaroos one that fills their upright withers height)
    // would move the shoulder joint too far: its swing is scaled down.
    const double scap = bone(b, kLeftShoulder);
    const double gain = 0.35 * std::min(1.0, 0.4 * body.fore_leg_m / std::max(scap, 1e-6));
    swing[s] = std::clamp(gain * sweep, -0.6, 0.6);
  }
  // Both scapulae take the mean swing: a left/right difference would move the shoulder joints
  // fore and aft and turn the facing direction (computed from the shoulders) with every stride.
  const double common = 0.5 * (swing[0] + swing[1]);
  placeShoulders(body, t, pose, common, common);
  if (scapula_swing_rad != nullptr) *scapula_swing_rad = common;
  const double humerus = bone(b, kLeftElbow), forearm = bone(b, kLeftWrist);
  const double femur = bone(b, kLeftKnee), tibia = bone(b, kLeftAnkle), meta = bone(b, kLeftFoot);
  for (int s = 0; s < 2; ++s) {
    const double side = s == 0 ? 1.0 : -1.0;
    const int shoulder = s == 0 ? kLeftShoulder : kRightShoulder;
    const int elbow = s == 0 ? kLeftElbow : kRightElbow;
    const int wrist = s == 0 ? kLeftWrist : kRightWrist;
    // Elbow points back; sprawlers turn it out to the side.
    const Vec3 pole = body.sprawler ? Vec3{side * 1.0, 0.3, -0.5} : Vec3{0, -0.15, -1};
    // A lifting foot out of reach is lowered toward the floor rather than dragged sideways.
    Vec3 ft = target[s == 0 ? kLF : kRF];
    {
      const double reach = 0.995 * (humerus + forearm);
      const Vec3 d = ft - pose[shoulder];
      const double horiz2 = d.x * d.x + d.z * d.z;
      if (d.norm() > reach && horiz2 < reach * reach && ft.y > 0)
        ft.y = std::max(0.0, pose[shoulder].y - std::sqrt(reach * reach - horiz2));
      // Too close for the folded leg (a low chest): a lifting foot stays low instead.
      const double fold = 1.02 * std::abs(humerus - forearm);
      if (d.norm() < fold && horiz2 < fold * fold && ft.y > 0)
        ft.y = std::max(0.0, std::min(ft.y, pose[shoulder].y - std::sqrt(fold * fold - horiz2)));
    }
    const TwoBoneResult r = solveLeg(pose[shoulder], humerus, forearm, ft, pole, side);
    placeBone(pose, b, elbow, r.mid - pose[shoulder]);
    placeAboveFloor(pose, b, wrist, r.end - pose[elbow], 0.0);
  }
  // Hind legs: metatarsus direction first (tilted back more as the foot trails the hip), then
  // hip -> stifle -> hock by IK with the stifle forward, then the foot along the metatarsus.
  for (int s = 0; s < 2; ++s) {
    const double side = s == 0 ? 1.0 : -1.0;
    const int hip = s == 0 ? kLeftHip : kRightHip;
    const int knee = s == 0 ? kLeftKnee : kRightKnee;
    const int ankle = s == 0 ? kLeftAnkle : kRightAnkle;
    const int footj = s == 0 ? kLeftFoot : kRightFoot;
    const Vec3& ft = target[s == 0 ? kLH : kRH];
    const double sweep = std::atan2(pose[hip].z - ft.z, std::max(1e-6, pose[hip].y - ft.y));
    // (Only while standing: a folded leg keeps the posture's metatarsus angle.)
    const double coupling = 0.5 * std::clamp(1.0 - p[kMetaTilt] / 0.5, 0.0, 1.0);
    const double alpha =
        std::clamp(body.meta_tilt0_rad + p[kMetaTilt] - coupling * sweep, -0.35, degToRad(88));
    // The metatarsus lines up with the leg as the foot trails (more reach at push-off) and leans
    // back under a foot placed ahead.
    auto hockFor = [&](double a) { return ft + Vec3{0, std::cos(a), -std::sin(a)} * meta; };
    Vec3 hock_target = hockFor(alpha);
    // Near full extension, turn the metatarsus toward the hip line until the stifle-hock pair
    // reaches (bisection on the blend; a leg at push-off is nearly straight).
    const double ft_reach = 0.985 * (femur + tibia);
    if ((hock_target - pose[hip]).norm() > ft_reach) {
      const double line = -std::atan2(pose[hip].z - ft.z, pose[hip].y - ft.y);
      double lo = 0, hi = 1;
      if ((hockFor(line) - pose[hip]).norm() <= ft_reach) {
        for (int it = 0; it < 10; ++it) {
          const double mid = 0.5 * (lo + hi);
          const bool ok = (hockFor(alpha + (line - alpha) * mid) - pose[hip]).norm() <= ft_reach;
          (ok ? hi : lo) = mid;
        }
      }
      hock_target = hockFor(alpha + (line - alpha) * hi);
    }
    // Still out of reach (a foot lifting off at the end of a long stance): lower the swing
    // target instead of dragging the foot toward the hip, so it does not scuff sideways.
    Vec3 foot_target = ft;
    const Vec3 to_hock = hock_target - pose[hip];
    const double horiz2 = to_hock.x * to_hock.x + to_hock.z * to_hock.z;
    if (to_hock.norm() > ft_reach && horiz2 < ft_reach * ft_reach && ft.y > 0) {
      const double drop =
          std::min(ft.y, (pose[hip].y - std::sqrt(ft_reach * ft_reach - horiz2)) - hock_target.y);
      if (drop > 0) {
        hock_target.y -= drop;
        foot_target.y -= drop;
      }
    }
    const Vec3 pole = body.sprawler ? Vec3{side * 1.0, 0.3, 0.5} : Vec3{0, -0.1, 1};
    const TwoBoneResult r = solveLeg(pose[hip], femur, tibia, hock_target, pole, side);
    placeBone(pose, b, knee, r.mid - pose[hip]);
    placeAboveFloor(pose, b, ankle, r.end - pose[knee], 0.0);
    Vec3 down = foot_target - pose[ankle];
    if (down.norm() < 1e-9) down = Vec3{0, -1, 0};
    // On target when the leg reaches; never through the floor when it does not.
    placeAboveFloor(pose, b, footj, down, 0.0);
  }

  // Neck and head: the neck follows half the trunk pitch (animals stabilise the head); lowering
  // the head blends toward the elevation that brings the muzzle to the ground.
  const double neck = bone(b, kNeck), head = bone(b, kHead);
  const double yaw_n = t.yaw_withers + p[kNeckYaw];
  double elev = body.neck_elev0_rad + p[kNeckPitch] + 0.5 * p[kPitch];
  double head_elev = body.head_pitch0_rad + p[kHeadPitch] + 0.3 * p[kPitch];
  if (p[kHeadDown] > 0 && neck > 0) {
    const double head_down = -1.15;
    const double need = 0.03 * body.scale_m - head * std::sin(head_down);
    const double s = std::clamp((need - pose[kSpine3].y) / neck, -0.98, 0.6);
    const double w = std::clamp(p[kHeadDown], 0.0, 1.0);
    elev += (std::asin(s) - elev) * w;
    head_elev += (head_down - head_elev) * w;
  }
  placeAboveFloor(pose, b, kNeck, dirFromAngles(yaw_n, elev));
  placeAboveFloor(pose, b, kHead, dirFromAngles(yaw_n + 0.3 * p[kNeckYaw], head_elev));

  // Tail: hangs back from the pelvis and follows its pitch; rests on the floor when low.
  const double tail_base = body.sprawler ? -0.12 : (body.hopper ? -0.35 : -0.3);
  const double tail_step = body.sprawler ? -0.05 : -0.3;
  const int tail[3] = {kTail1, kTail2, kTail3};
  for (int k = 0; k < 3; ++k) {
    // (Never past straight down: beyond it the tail would swing under the body.)
    const double el = std::clamp(
        tail_base + tail_step * k + p[kTailLift] * (1 + 0.3 * k) + p[kPitch] * 0.8, -1.45, 1.3);
    const double yw = p[kTailYaw] * (k + 1) / 3.0 - p[kBend] * 0.5 * (k + 1) / 3.0;
    placeAboveFloor(pose, b, tail[k],
                    Vec3{std::sin(yw) * std::cos(el), std::sin(el), -std::cos(yw) * std::cos(el)});
  }

  for (Vec3& v : pose) v = rotateY(v, heading_rad) + anchor;
}

}  // namespace xmogen::quad
