#include "core/skeleton.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace xmogen {

namespace {

constexpr std::array<JointInfo, kNumJoints> kJoints{{
    {"pelvis", -1, kPelvis},
    {"left_hip", kPelvis, kRightHip},
    {"right_hip", kPelvis, kLeftHip},
    {"spine1", kPelvis, kSpine1},
    {"left_knee", kLeftHip, kRightKnee},
    {"right_knee", kRightHip, kLeftKnee},
    {"spine2", kSpine1, kSpine2},
    {"left_ankle", kLeftKnee, kRightAnkle},
    {"right_ankle", kRightKnee, kLeftAnkle},
    {"spine3", kSpine2, kSpine3},
    {"left_foot", kLeftAnkle, kRightFoot},
    {"right_foot", kRightAnkle, kLeftFoot},
    {"neck", kSpine3, kNeck},
    {"left_collar", kSpine3, kRightCollar},
    {"right_collar", kSpine3, kLeftCollar},
    {"head", kNeck, kHead},
    {"left_shoulder", kLeftCollar, kRightShoulder},
    {"right_shoulder", kRightCollar, kLeftShoulder},
    {"left_elbow", kLeftShoulder, kRightElbow},
    {"right_elbow", kRightShoulder, kLeftElbow},
    {"left_wrist", kLeftElbow, kRightWrist},
    {"right_wrist", kRightElbow, kLeftWrist},
    {"tail1", kPelvis, kTail1},
    {"tail2", kTail1, kTail2},
    {"tail3", kTail2, kTail3},
}};

// Rest directions written for the left side and the midline; the right side is mirrored (x -> -x)
// when the table is built so that the two sides can never disagree.
struct RestSpec {
  int joint;
  Vec3 dir;
};

// Human T-pose facing +Z. Hips sit below and beside the pelvis, the foot bone (ankle -> toe) points
// forward and down, the collar rises outward to the shoulder, the arms are horizontal. The tail
// bones have length 0 for humans; their direction (backwards) only matters for other species.
constexpr RestSpec kBipedRest[] = {
    {kLeftHip, {0.7, -0.71, 0}},   {kSpine1, {0, 1, -0.05}},     {kLeftKnee, {0, -1, 0}},
    {kSpine2, {0, 1, 0.05}},       {kLeftAnkle, {0, -1, 0}},     {kSpine3, {0, 1, 0}},
    {kLeftFoot, {0, -0.45, 0.89}}, {kNeck, {0, 1, -0.1}},        {kLeftCollar, {0.55, 0.83, 0}},
    {kHead, {0, 0.95, 0.3}},       {kLeftShoulder, {1, 0.2, 0}}, {kLeftElbow, {1, 0, 0}},
    {kLeftWrist, {1, 0, 0}},       {kTail1, {0, -0.3, -1}},      {kTail2, {0, -0.5, -1}},
    {kTail3, {0, -0.7, -1}},
};

// Quadruped standing pose, spine along +Z (pelvis at the rump, spine3 at the withers).
// Hind leg: hip -> stifle (femur, down and forward) -> hock (tibia, down and back) -> hind foot
// (metatarsus, nearly vertical). Fore leg: collar = top of the scapula beside the withers,
// collar -> shoulder joint (scapula, down and forward), shoulder -> elbow (humerus, down and back),
// elbow -> fore foot (forearm and foot as one rigid segment, vertical). Neck rises forward to the
// poll; the head points forward and a little down. The tail hangs back and down.
constexpr RestSpec kQuadrupedRest[] = {
    {kLeftHip, {0.95, -0.3, 0}},       {kSpine1, {0, 0.05, 1}},
    {kLeftKnee, {0, -0.87, 0.5}},      {kSpine2, {0, 0, 1}},
    {kLeftAnkle, {0, -0.7, -0.71}},    {kSpine3, {0, 0.08, 1}},
    {kLeftFoot, {0, -0.99, 0.12}},     {kNeck, {0, 0.7, 0.71}},
    {kLeftCollar, {0.5, -0.87, 0.05}}, {kHead, {0, -0.35, 0.94}},
    {kLeftShoulder, {0, -0.85, 0.53}}, {kLeftElbow, {0, -0.87, -0.5}},
    {kLeftWrist, {0, -1, 0.04}},       {kTail1, {0, -0.3, -0.95}},
    {kTail2, {0, -0.6, -0.8}},         {kTail3, {0, -0.8, -0.6}},
};

template <size_t N>
std::array<Vec3, kNumBones> buildRest(const RestSpec (&spec)[N]) {
  std::array<Vec3, kNumBones> dirs{};
  for (const RestSpec& s : spec) {
    const Vec3 d = s.dir.normalized();
    dirs[s.joint - 1] = d;
    const int m = kJoints[s.joint].mirror;
    if (m != s.joint) dirs[m - 1] = {-d.x, d.y, d.z};
  }
  return dirs;
}

}  // namespace

std::string_view bodyPlanName(BodyPlan plan) {
  return plan == BodyPlan::kBiped ? "biped" : "quadruped";
}

bool parseBodyPlan(std::string_view name, BodyPlan* plan) {
  if (name == "biped") {
    *plan = BodyPlan::kBiped;
    return true;
  }
  if (name == "quadruped") {
    *plan = BodyPlan::kQuadruped;
    return true;
  }
  return false;
}

const std::array<JointInfo, kNumJoints>& jointTable() { return kJoints; }

const char* jointName(int joint) { return kJoints[joint].name; }

int jointIndex(std::string_view name) {
  for (int j = 0; j < kNumJoints; ++j)
    if (name == kJoints[j].name) return j;
  return -1;
}

const std::vector<int>& footJoints(BodyPlan plan) {
  static const std::vector<int> biped{kLeftAnkle, kRightAnkle, kLeftFoot, kRightFoot};
  static const std::vector<int> quadruped{kLeftFoot, kRightFoot, kLeftWrist, kRightWrist};
  return plan == BodyPlan::kBiped ? biped : quadruped;
}

const std::array<Vec3, kNumBones>& restDirections(BodyPlan plan) {
  static const std::array<Vec3, kNumBones> biped = buildRest(kBipedRest);
  static const std::array<Vec3, kNumBones> quadruped = buildRest(kQuadrupedRest);
  return plan == BodyPlan::kBiped ? biped : quadruped;
}

namespace {

// FK of the rest directions, with the trunk (spine, neck, head) pitched by `pitch_rad` about the
// pelvis; the legs (collars included) and the tail keep their rest directions in the world.
std::array<Vec3, kNumJoints> pitchedRest(BodyPlan plan, const BoneLengths& bones,
                                         double pitch_rad) {
  const auto& dirs = restDirections(plan);
  const double c = std::cos(pitch_rad), s = std::sin(pitch_rad);
  auto pitch = [&](const Vec3& d) { return Vec3{d.x, c * d.y + s * d.z, -s * d.y + c * d.z}; };
  std::array<Vec3, kNumJoints> p{};
  // Parents precede children in the table, so one forward pass is FK.
  for (int j = 1; j < kNumJoints; ++j) {
    const bool trunk = j == kSpine1 || j == kSpine2 || j == kSpine3 || j == kNeck || j == kHead;
    p[j] = p[parentOf(j)] + (trunk ? pitch(dirs[j - 1]) : dirs[j - 1]) * bones[j - 1];
  }
  return p;
}

double lowest(const std::array<Vec3, kNumJoints>& p, int a, int b) {
  return std::min(p[a].y, p[b].y);
}

}  // namespace

std::array<Vec3, kNumJoints> restPose(BodyPlan plan, const BoneLengths& bones) {
  std::array<Vec3, kNumJoints> p = pitchedRest(plan, bones, 0);
  if (plan == BodyPlan::kQuadruped) {
    // Legs of different lengths would leave one pair of feet in the air with a level spine; the
    // standing rest pose pitches the trunk (within +-35 deg) so that fore and hind feet both
    // stand on the floor. Fore minus hind foot height falls as the front rises: bisect.
    auto gap = [&](double pitch) {
      const auto q = pitchedRest(plan, bones, pitch);
      return lowest(q, kLeftWrist, kRightWrist) - lowest(q, kLeftFoot, kRightFoot);
    };
    constexpr double kMaxPitch = 0.61;       // 35 deg
    double lo = -kMaxPitch, hi = kMaxPitch;  // negative pitch raises the front (y' = c y + s z)
    if (gap(lo) * gap(hi) < 0) {
      for (int i = 0; i < 50; ++i) {
        const double mid = 0.5 * (lo + hi);
        (gap(mid) * gap(lo) > 0 ? lo : hi) = mid;
      }
      p = pitchedRest(plan, bones, 0.5 * (lo + hi));
    } else {
      p = pitchedRest(plan, bones, std::abs(gap(lo)) < std::abs(gap(hi)) ? lo : hi);
    }
  }
  double min_y = std::numeric_limits<double>::infinity();
  for (const Vec3& v : p) min_y = std::min(min_y, v.y);
  for (Vec3& v : p) v.y -= min_y;
  return p;
}

BoneLengths boneLengthsOf(const Vec3* joints) {
  BoneLengths b{};
  for (int j = 1; j < kNumJoints; ++j) b[j - 1] = (joints[j] - joints[parentOf(j)]).norm();
  return b;
}

double facingHeading(const Vec3* joints) {
  const Vec3 across = (joints[kFaceJoints.left_hip] - joints[kFaceJoints.right_hip]) +
                      (joints[kFaceJoints.left_shoulder] - joints[kFaceJoints.right_shoulder]);
  const Vec3 forward = cross(across, Vec3{0, 1, 0});
  return headingOf(forward);
}

}  // namespace xmogen
