// Internal building blocks of the biped (human) synthesiser, shared by the zoo_biped_*.cpp files.
// Not part of the public API: include core/zoo_biped.h instead.
//
// How a clip is made (synthesizeBiped in zoo_biped.cpp):
//  1. the plan is laid out on the 20 fps timeline (ActionSlot per action, with its own random
//     variations drawn once);
//  2. a root track (ground point under the body + heading) is integrated on a fine time grid;
//  3. every action appends foot contacts (planted ankle positions with time windows) for the
//     two feet; between two contacts the foot swings along a style-specific path;
//  4. every action writes body controls (pelvis offset, trunk/head angles, wrist targets) for
//     each frame; consecutive actions are cross-faded in control space, never in joint space;
//  5. a pose solver turns root + controls + feet into 25 joints: bones are placed along rotated
//     rest directions with the species' exact lengths, arms and legs by two-bone IK.
// Because every joint is parent + unit direction * bone length (or analytic IK that preserves
// lengths), bone lengths are exact in every frame whatever the blend.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "core/gravity.h"
#include "core/rng.h"
#include "core/skeleton.h"
#include "core/species.h"
#include "core/vec3.h"
#include "core/zoo_action.h"
#include "core/zoo_common.h"

namespace xmogen::biped {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDt_s = 1.0 / 20.0;  // one frame at the system's 20 fps
constexpr int kLeft = 0, kRight = 1;  // foot / arm index; left is +x in the body frame

// ---------------------------------------------------------------- rotations
// 3x3 rotation stored as its columns (images of the x, y, z axes).
struct Mat3 {
  Vec3 cx{1, 0, 0}, cy{0, 1, 0}, cz{0, 0, 1};
  Vec3 operator*(const Vec3& v) const { return cx * v.x + cy * v.y + cz * v.z; }
  Mat3 operator*(const Mat3& o) const { return {*this * o.cx, *this * o.cy, *this * o.cz}; }
  // Inverse of a rotation = transpose.
  Vec3 transposeTimes(const Vec3& v) const { return {dot(cx, v), dot(cy, v), dot(cz, v)}; }
};
// Pitch: positive tips +y towards +z (a forward bow for a subject facing +z).
inline Mat3 rotX(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {{1, 0, 0}, {0, c, s}, {0, -s, c}};
}
// Yaw: positive turns +z towards +x (a left turn), the convention of rotateY in vec3.h.
inline Mat3 rotY(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {{c, 0, -s}, {0, 1, 0}, {s, 0, c}};
}
// Roll: positive tips +y towards -x; callers use rotZ(-lean_left) so "lean left" reads positive.
inline Mat3 rotZ(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {{c, s, 0}, {-s, c, 0}, {0, 0, 1}};
}
// Yaw, then pitch, then roll (lean left positive): the order used for pelvis, trunk and head.
inline Mat3 yawPitchRoll(double yaw, double pitch, double lean_left) {
  return rotY(yaw) * rotX(pitch) * rotZ(-lean_left);
}

inline double lerpD(double a, double b, double t) { return a + (b - a) * t; }
// Interpolates angles along the shorter arc.
inline double lerpAngle(double a, double b, double t) { return a + wrapAngle(b - a) * t; }
// Piecewise-smooth interpolation through keys (t ascending) with zero slope at every key.
double keyframes(const double* times, const double* values, int n, double t);

// ---------------------------------------------------------------- body measurements
// Everything the synthesiser needs to know about one human build, derived from its bones.
struct Dims {
  BoneLengths bones{};
  double thigh_m = 0, shank_m = 0, leg_m = 0;  // leg_m = thigh + shank (hip -> ankle, straight)
  double foot_m = 0;                           // ankle -> toe joint
  double ankle_height_m = 0;                   // ankle above the floor with the foot flat
  Vec3 foot_flat_dir;                          // ankle -> toe, foot flat, facing +z (unit)
  std::array<Vec3, 2> hip_offset;              // pelvis -> hip in the pelvis frame
  std::array<Vec3, 2> shoulder_in_chest;       // spine3 -> shoulder in the chest frame
  double upper_arm_m = 0, forearm_m = 0, arm_m = 0;
  double stand_pelvis_y_m = 0;  // pelvis height standing with the knees almost straight
  double seat_pelvis_y_m = 0;   // pelvis height seated on the floor
  double lie_pelvis_y_m = 0;    // pelvis height lying on the back
  double sit_back_m = 0;        // pelvis behind the feet when seated with the knees up
  double stature_m = 0;         // top joint (head) of the rest pose above the floor
  double stance_width_m = 0;    // lateral distance between the ankles standing
  double hip_height_m = 0;      // Froude leg length (species table)
  double walk_mps = 0, jog_mps = 0, top_mps = 0;
  double size = 1;  // leg length relative to an adult man (0.86 m), for scaling
};
Dims makeDims(const Species& species);

// ---------------------------------------------------------------- root track
// Ground point under the body and heading on a fine grid (kSub samples per frame), so that
// foot placement can ask for the root at any time, including before frame 0 for clips that start
// mid-stride.
struct RootSample {
  double x = 0, z = 0, heading = 0;
  double v_fwd = 0, v_side = 0;  // body-frame velocity (m/s): forward (+z) and left (+x)
  double yaw_rate = 0;           // rad/s
};

class RootTrack {
 public:
  static constexpr int kSub = 8;  // samples per frame
  void reset(double t_begin_s, double t_end_s);
  // Samples at t (linear interpolation, clamped to the covered range).
  RootSample at(double t_s) const;
  Vec3 ground(double t_s) const {
    const RootSample r = at(t_s);
    return {r.x, 0, r.z};
  }
  // Integrates forward from t_from to t_to (both inside the range) with the body-frame velocity
  // and heading given by `motion(t, &v_fwd, &v_side, &heading)`, starting from the sample at
  // t_from; everything after t_to then holds the final state (a stationary root) until a later
  // call overwrites it.
  template <typename Fn>
  void integrate(double t_from, double t_to, Fn motion);
  double beginTime() const { return t_begin_; }

 private:
  int indexOf(double t) const;
  double t_begin_ = 0;
  double step_s_ = kDt_s / kSub;
  std::vector<RootSample> s_;
};

template <typename Fn>
void RootTrack::integrate(double t_from, double t_to, Fn motion) {
  int i0 = indexOf(t_from);
  const int i1 = std::min(indexOf(t_to), static_cast<int>(s_.size()) - 1);
  RootSample cur = s_[i0];
  for (int i = i0; i < i1; ++i) {
    const double t = t_begin_ + i * step_s_;
    double vf0, vs0, h0, vf1, vs1, h1;
    motion(t, &vf0, &vs0, &h0);
    motion(t + step_s_, &vf1, &vs1, &h1);
    if (i == i0) {
      cur.heading = h0;
      cur.v_fwd = vf0;
      cur.v_side = vs0;
      s_[i] = cur;
    }
    // Trapezoidal rule on the world velocity: second-order accurate, plenty at 160 Hz.
    const Vec3 w0 = rotateY({vs0, 0, vf0}, h0), w1 = rotateY({vs1, 0, vf1}, h1);
    cur.x += 0.5 * (w0.x + w1.x) * step_s_;
    cur.z += 0.5 * (w0.z + w1.z) * step_s_;
    cur.yaw_rate = (h1 - h0) / step_s_;
    cur.heading = h1;
    cur.v_fwd = vf1;
    cur.v_side = vs1;
    s_[i + 1] = cur;
  }
  RootSample hold = s_[i1];
  hold.v_fwd = hold.v_side = hold.yaw_rate = 0;
  for (size_t i = i1 + 1; i < s_.size(); ++i) s_[i] = hold;
}

// ---------------------------------------------------------------- feet
// How a foot travels between two contacts.
enum class Swing {
  kStep,  // ground step: smooth horizontal transfer with a lift
  kHold,  // hop's free leg: lifted behind with the knee bent for the whole swing
  kKick,  // a front kick: chamber, extend, retract, put down
  kTuck,  // a two-footed jump: follows the ballistic body with a small tuck
};

// One planted interval of a foot. The ankle position is the flat-foot position; during the
// first roll_on_s the foot rolls from pitch_on to flat, during the last roll_off_s from flat to
// pitch_off. Positive pitch = toes up, pivoting about the ankle (heel strike); negative = heel up,
// pivoting about the toe (toe-off, forefoot landing), so the joint on the floor never slides.
struct Contact {
  double t_on = -kInf, t_off = kInf;
  Vec3 ankle;
  double yaw = 0;                      // world yaw of the foot, radians
  double pitch_on = 0, pitch_off = 0;  // radians
  double roll_on_s = 0, roll_off_s = 0;
  Swing swing_after = Swing::kStep;  // style of the swing that leaves this contact
  double lift_m = 0;                 // swing height (kStep/kHold) or tuck height (kTuck)
  double apex_m = 0;                 // kTuck: body rise at the apex of the flight
};

struct FootFrame {
  Vec3 ankle;      // world ankle target
  Vec3 dir;        // world unit direction ankle -> toe
  double yaw = 0;  // world yaw of the foot, radians
  bool stance = false;
  double stance_phase = 0.5;  // 0 at touchdown, 1 at lift-off (0.5 for an open-ended contact)
  double swing_phase = 0;     // 0..1 while swinging
};

// Unit direction ankle -> toe for a foot with yaw and pitch (toes up positive).
Vec3 footDirection(const Dims& d, double yaw, double pitch);

// Evaluates one foot at time t. `cursor` is advanced monotonically for speed (start at 0).
FootFrame evalFoot(const Dims& d, const std::vector<Contact>& contacts, const RootTrack& root,
                   int foot, double t, size_t* cursor);

// ---------------------------------------------------------------- body controls
// Everything above the feet, in the body frame (heading removed). Cross-fades lerp these.
struct Controls {
  Vec3 pelvis_offset;  // pelvis relative to the root ground point (y = pelvis height)
  double pelvis_yaw = 0, pelvis_pitch = 0, pelvis_lean = 0;  // rad; lean left positive
  double spine_yaw = 0, spine_pitch = 0, spine_lean = 0;     // trunk bend pelvis -> chest
  double head_yaw = 0, head_pitch = 0, head_lean = 0;        // head relative to the chest
  std::array<Vec3, 2> wrist;  // wrist target relative to spine3, chest frame
  std::array<Vec3, 2> elbow;  // elbow pole direction, chest frame
};
Controls blend(const Controls& a, const Controls& b, double w);

enum class Posture { kStanding, kSeated, kLying };

// Arm from angles (chest frame): swing forward (rad, about the lateral axis; 0 = hanging down),
// abduction out to the side, elbow flexion (forearm bends forward/up). Writes wrist and pole.
void armFromAngles(const Dims& d, int side, double swing_fwd, double abduct, double elbow_flex,
                   Controls* c);
// Arm reaching a point given relative to its own shoulder in the chest frame (x mirrored for the
// right arm, so +x is always outward); `pole` likewise (default: elbow back and out).
void armToward(const Dims& d, int side, const Vec3& rel_to_shoulder, const Vec3& pole, Controls* c);

// Neutral controls of a posture (standing relaxed, seated knees up with hands on the floor,
// lying on the back with the knees up).
Controls neutralControls(const Dims& d, Posture posture);

// Chest frame (relative to the body frame) of a set of controls, and spine3's position relative to
// the root ground point; used to express world-space hand targets as chest-frame targets.
void chestFrame(const Dims& d, const Controls& c, Mat3* r_chest, Vec3* spine3);
// Converts a body-frame point (relative to the root ground point) into a wrist target.
Vec3 bodyPointToWrist(const Dims& d, const Controls& c, const Vec3& body_point);

// Builds one pose. Lowers the pelvis when a leg could not reach its foot target, so planted
// feet stay exactly on their targets.
void solvePose(const Dims& d, const RootSample& root, const Controls& c,
               const std::array<FootFrame, 2>& feet, Pose* out);

// ---------------------------------------------------------------- actions on the timeline
struct ActionSlot {
  ActionSpec spec;
  ActionSpec motion_spec;  // spec as performed: speed scaled by cruise_scale
  int f0 = 0, f1 = 0;      // frames [f0, f1)
  double t0 = 0, t1 = 0;   // seconds
  Posture posture_in = Posture::kStanding, posture_out = Posture::kStanding;
  bool stepping = false;    // uses the step scheduler (locomotion, turn in place)
  double cruise_scale = 1;  // speed boost compensating ramps so the mean speed matches
  double t_start = 0;       // when the action's own foot work starts (after the feet settle)
  // Random variations drawn once per action.
  std::array<double, 8> var{};
  double heading_in = 0;  // body heading when the action starts (sum of earlier turns)
  // Event times of repeated actions (jump take-off/landing pairs, kick windows, beats).
  std::vector<double> events;
  double apex_m = 0;      // jump, jacks: body rise at the apex of each flight
  double distance_m = 0;  // jump: forward distance of each jump
  double width_m = 0;     // jacks, dance: extra stance width when the feet go out
  double beat_s = 0;      // dance: one step
};

struct BipedGait {
  double cycle_s = 1;  // one stride (both feet)
  double duty = 0.6;   // stance fraction of a stride
  double stride_m = 1;
  double lift_m = 0.1;
  double pitch_on = 0, pitch_off = 0;    // radians, as in Contact
  double roll_on = 0.1, roll_off = 0.3;  // fractions of the stance spent rolling
  double width_m = 0.15;
  double toe_out_rad = 0.1;
  double place = 0.5;   // fraction of the stance at which the foot is under the hip
  double bob_m = 0.02;  // pelvis bob: walk highest at midstance, run lowest
  bool running = false;
};
BipedGait gaitFor(const Dims& d, const ActionSpec& spec);

// Body velocity (forward, left) of a stepping action at cruise, m/s.
void cruiseVelocity(const ActionSpec& spec, double* v_fwd, double* v_side);

// Locomotion / stepping body controls (arm swing and pelvis rotation from the actual feet).
Controls locomotionControls(const Dims& d, const ActionSlot& a, const BipedGait& g,
                            const RootSample& root, const std::array<FootFrame, 2>& feet, double t);

// Body controls of a non-stepping action at time t.
Controls gestureControls(const Dims& d, const ActionSlot& a, double t);
Controls postureControls(const Dims& d, const ActionSlot& a, double t);
Controls moveControls(const Dims& d, const ActionSlot& a, double t);  // jump, jacks, kick, dance
bool isMoveAction(ActionKind k);
bool isPostureAction(ActionKind k);  // sit, lie down, stand up

// Foot work of non-stepping actions (jumps, jacks, kicks, dance) appended to the contacts.
// Returns the time at which both feet are planted again.
struct FootWork {
  const Dims* d;
  const RootTrack* root;
  std::array<std::vector<Contact>, 2>* contacts;
};
// Lays out the event times of a move action (a->events, apex, distance) inside
// [a->t_start, a->t1].
void planMoveTimes(const Dims& d, ActionSlot* a);
// Body velocity and heading of a move at time t (a jump travels and turns only in flight).
void moveRootMotion(const ActionSlot& a, double t, double* v_fwd, double* heading);
// Appends the move's contacts; returns when both feet are planted for good.
double addMoveContacts(const FootWork& w, const ActionSlot& a);

// Appends a contact for `foot`, closing its previous contact `swing_s` before `c.t_on` (when
// that contact was still open or would end too late).
void pushContact(std::vector<Contact>* list, const Contact& c, double swing_s, Swing style,
                 double lift_m);

// The foot that takes the first step of a stepping action started from standing.
int firstSteppingFoot(const ActionSlot& slot);
// Schedules the contacts of the stepping actions slots[i0..i1] (one segment). Without
// from_clip_start the feet start planted and the first step lifts after slots[i0].t_start; without
// to_clip_end the feet settle side by side after slots[i1].t1. Returns when they are planted.
double scheduleSteps(const Dims& d, const RootTrack& root, const std::vector<ActionSlot>& slots,
                     int i0, int i1, bool from_clip_start, bool to_clip_end, double clip_end_s,
                     std::array<std::vector<Contact>, 2>* contacts);

// Standing foothold of a foot for a root ground point and heading.
Contact standingContact(const Dims& d, int foot, const Vec3& ground, double heading);

}  // namespace xmogen::biped
