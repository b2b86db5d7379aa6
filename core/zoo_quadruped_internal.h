// Internals of the quadruped zoo, shared by its feature files (not part of the public API):
//   zoo_quadruped_body.cpp    standing geometry of a species and the per-frame pose builder (IK)
//   zoo_quadruped_gait.cpp    gait choice, footfall phases, duty factors, stride from speed
//   zoo_quadruped_actions.cpp what every action does to the body over its own time
//   zoo_quadruped_synth.cpp   the clip timeline: blends, speeds, turns, root path
//   zoo_quadruped_feet.cpp    the foot planner (plant, swing, carry) and the output frames
//   zoo_quadruped_plan.cpp    which actions a species can do and the random action plans
//
// The motion is described per frame by a small vector of body parameters (offsets from the
// standing pose) plus four foot targets in the world. Parameters blend linearly between actions;
// foot targets never blend: a foot is planted at a world foothold or swings between two, so a
// planted foot cannot slide. Every joint is placed as parent + unit direction * bone length or by
// two-bone IK, so bone lengths are exact in every frame.
#pragma once

#include <array>
#include <vector>

#include "core/gravity.h"
#include "core/motion_clip.h"
#include "core/rng.h"
#include "core/species.h"
#include "core/zoo_action.h"
#include "core/zoo_common.h"

namespace xmogen::quad {

constexpr double kDt = 1.0 / 20.0;  // s per frame (kFps)

// Feet in planner order. Joint indices: hind feet 10/11, fore feet (wrists) 20/21.
enum Foot : int { kLH = 0, kRH = 1, kLF = 2, kRF = 3, kNumFeet = 4 };
constexpr std::array<int, kNumFeet> kFootJoint{kLeftFoot, kRightFoot, kLeftWrist, kRightWrist};
inline bool isFore(int foot) { return foot >= kLF; }
inline double sideSign(int foot) { return (foot == kLH || foot == kLF) ? 1.0 : -1.0; }

// Body parameters: offsets from the standing pose, blended linearly between actions.
enum Param : int {
  kPelvisDy,   // m, pelvis height offset (negative = lower)
  kRootDz,     // m, pelvis offset along the body's forward axis from its standing place
  kPitch,      // rad, trunk pitch offset, positive = nose up
  kRoll,       // rad, trunk roll, positive = left side down
  kFlex,       // rad, spine arch per segment, positive = back arched up
  kBend,       // rad, lateral spine bend at the withers, positive = front turned left
  kNeckPitch,  // rad, neck elevation offset
  kNeckYaw,    // rad, neck yaw, positive = left
  kHeadPitch,  // rad, head pitch offset, positive = nose up
  kHeadDown,   // 0..1, head lowered to the ground (graze, sniff)
  kTailLift,   // rad
  kTailYaw,    // rad, positive = tail to the left
  kMetaTilt,   // rad, extra tilt of the hind metatarsus from vertical (folds the hock down)
  kFootDz0,    // m, body-frame forward offset of the nominal foothold, per foot (LH RH LF RF)
  kFootDz1,
  kFootDz2,
  kFootDz3,
  kFootSpread,  // m, extra lateral spread of every foothold
  kCarry0,      // 0..1, > 0.5 means the foot leaves the ground and is carried by the body
  kCarry1,
  kCarry2,
  kCarry3,
  kNumParams
};
using BodyParams = std::array<double, kNumParams>;

// Standing geometry of one species, derived from its bone lengths.
struct QuadBody {
  BoneLengths bones{};
  double hip_height_m = 0;        // Froude leg length h (species value, for gait timing)
  double pelvis_y_m = 0;          // standing pelvis height
  double pitch0_rad = 0;          // standing trunk pitch (withers above rump is positive)
  double meta_tilt0_rad = 0;      // standing metatarsus tilt from vertical (hock behind foot)
  double pivot_m = 0;             // pelvis is this far behind the body's turning point (mid-trunk)
  double trunk_m = 0;             // pelvis -> spine3 length
  double hind_leg_m = 0;          // femur + tibia + metatarsus
  double fore_leg_m = 0;          // humerus + forearm/foot
  double max_sweep_m = 0;         // stance sweep (body travel over a planted foot) within reach
  double stand_hip_y_m = 0;       // hip joint height standing
  double stand_shoulder_y_m = 0;  // shoulder joint height standing
  double side_hind_m = 0, side_fore_m = 0;  // feet out to the side of hip/shoulder (sprawlers)
  double graze_pitch_rad = 0;  // trunk pitch that brings a short-necked muzzle to the ground
  double neck_elev0_rad = 0;   // standing neck elevation
  double head_pitch0_rad = 0;  // standing head pitch (negative = nose down)
  // Nominal footholds in the anchor frame (x left, z forward, anchor = turning point).
  std::array<Vec3, kNumFeet> nominal{};
  // Sit and lie postures (filled by deriveBody).
  BodyParams sit{}, lie{};
  bool sprawler = false;  // komodo dragon, crocodile: wide low stance, elbows out
  bool hopper = false;    // kangaroo: bipedal hop, forelimbs carried
  double scale_m = 0;     // overall size used by amplitudes (= hip height)
};

QuadBody deriveBody(const Species& species);
// Stance sweep the legs reach with the trunk lowered by `crouch_m` (80% of the geometric limit
// at 97% leg extension, allowing 4% of h of trunk bounce).
double stanceSweep(const QuadBody& body, double crouch_m);

// Builds one frame of 25 joints in the world from the anchor (ground point under mid-trunk),
// heading and body parameters. `feet` are the foot targets in the world; a target out of reach
// is approached as closely as the leg allows, never through the floor.
// `scapula_swing_rad`, when given, receives the scapula swing the fore legs took.
void buildPose(const QuadBody& body, const Vec3& anchor, double heading_rad, const BodyParams& p,
               const std::array<Vec3, kNumFeet>& feet, Pose& out,
               double* scapula_swing_rad = nullptr);

// Hip and shoulder joints (the tops of the four legs, planner order) in the anchor frame, with
// the scapulae swung back by `scapula_swing_rad` (as buildPose reports it).
std::array<Vec3, kNumFeet> limbRoots(const QuadBody& body, const BodyParams& p,
                                     double scapula_swing_rad);
// Longest distance from limb root to foot that the leg reaches comfortably.
double legReach(const QuadBody& body, int foot);

// Carried-foot target (tucked under the body) in the anchor frame for the given parameters.
Vec3 carriedFootLocal(const QuadBody& body, const BodyParams& p, int foot);

// ---- gaits ----
enum class GaitKind {
  kWalk,
  kAmble,
  kPace,
  kTrot,
  kCanter,
  kGallopTransverse,
  kGallopRotary,
  kHalfBound,
  kBound,
  kBipedalHop,
  kPentapedal
};

struct Gait {
  GaitKind kind = GaitKind::kWalk;
  double freq_hz = 1;                     // strides per second
  std::array<double, kNumFeet> offset{};  // touchdown phase per foot (LH RH LF RF)
  std::array<double, kNumFeet> duty{};    // stance fraction per foot
  double lift_m = 0;                      // swing foot clearance
  double crouch_m = 0;                    // trunk lowered this much for a longer stance
  double sweep_m = 0;                     // stance sweep the legs reach in this gait
  double bounce_m = 0;                    // trunk vertical amplitude
  bool vaulting = true;                   // walk-like (COM high at midstance) vs bouncing
  bool fore_carried = false;              // bipedal hop: fore feet never touch down
  int bounces_per_stride = 2;             // 2 for symmetric gaits, 1 for canter/gallop/bound
};

// Gait for a locomotion kind at a ground speed (m/s, negative = backward).
Gait gaitFor(const Species& species, const QuadBody& body, ActionKind kind, double speed_mps,
             bool left_lead);
// Highest speed at which the kind keeps the feet within reach (the planner clamps to it).
double maxFeasibleSpeed(const Species& species, const QuadBody& body, ActionKind kind);
// Distance the body may travel over one planted foot before the leg runs out of reach.
double maxStanceSweep(const QuadBody& body);
bool usesRotaryGallop(const Species& species);
bool prefersPace(const Species& species);
bool isSprawler(const Species& species);
bool isHopper(const Species& species);

// ---- actions ----
enum class Posture { kStand, kSit, kLie };

// One action placed on the clip's timeline, with what synthesis precomputed for it.
struct ActionInstance {
  ActionSpec spec;
  int first_frame = 0;
  int num_frames = 0;
  Posture from = Posture::kStand, to = Posture::kStand;
  bool stepping = false;  // feet step on the gait clock (locomotion, sniff)
  Gait gait;
  double phase0 = 0;     // gait phase at the action's start
  double creep_mps = 0;  // sniff's creeping speed
  // Random variation drawn once per action (look-around targets, amplitudes...).
  std::array<double, 8> var{};
};

// Body parameters and forward ground speed (m/s) of an action at local time t_s (clamped to the
// action, so it can be evaluated a little outside it for blends).
void evalAction(const QuadBody& body, const ActionInstance& a, double t_s, BodyParams* p,
                double* speed_mps);
BodyParams postureParams(const QuadBody& body, Posture posture);

// The clip as synthesis lays it out: per-frame blended body parameters, ground speed, heading
// and anchor (root path), and which action owns each frame.
struct ClipTimeline {
  const QuadBody* body = nullptr;
  int frames = 0;
  std::vector<BodyParams> params;
  std::vector<double> speed, heading;  // m/s along the heading; rad
  std::vector<Vec3> anchor;            // ground point under mid-trunk, world
  std::vector<int> owner;              // action index per frame
  // Per action, the time span (s) in which its gait clock drives the feet (an action's own
  // span, extended into a neighbouring non-stepping action's half of the blend).
  std::vector<double> win_lo, win_hi;

  // Nominal foothold of `foot` for the posture at time t (s), on the floor, in the world.
  // Outside the clip the body is extrapolated at its boundary speed.
  Vec3 desired(int foot, double t) const;
  // Where a carried foot is held at a frame: tucked under the body, clear of the floor.
  Vec3 carried(int foot, int frame) const;
};

// Plans the four feet over the timeline (zoo_quadruped_feet.cpp) and writes every frame.
void planFeetAndPose(const QuadBody& body, const std::vector<ActionInstance>& acts,
                     const ClipTimeline& tl, MotionClip* clip);

}  // namespace xmogen::quad
