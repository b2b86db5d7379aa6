// The 25-joint skeleton shared by every species (DESIGN §2): joints 0-21 in HumanML3D order plus
// a virtual tail chain pelvis -> tail1 -> tail2 -> tail3. The whole topology lives in one table
// (skeleton.cpp); nothing else in the code base may hard-code joint indices except through the
// named constants below.
//
// Conventions: metres, y-up, the subject faces +Z, its left side is +X, floor at y = 0.
// Bone j (1..24) links parent(j) -> j; BoneLengths[j-1] is its length.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "core/vec3.h"

namespace xmogen {

constexpr int kNumJoints = 25;
constexpr int kNumBones = 24;

// Named joint indices (HumanML3D order for 0-21).
enum Joint : int {
  kPelvis = 0,
  kLeftHip,
  kRightHip,
  kSpine1,
  kLeftKnee,
  kRightKnee,
  kSpine2,
  kLeftAnkle,
  kRightAnkle,
  kSpine3,
  kLeftFoot,
  kRightFoot,
  kNeck,
  kLeftCollar,
  kRightCollar,
  kHead,
  kLeftShoulder,
  kRightShoulder,
  kLeftElbow,
  kRightElbow,
  kLeftWrist,
  kRightWrist,
  kTail1,
  kTail2,
  kTail3
};

enum class BodyPlan { kBiped, kQuadruped };

std::string_view bodyPlanName(BodyPlan plan);
// Parses "biped" / "quadruped"; returns false for anything else.
bool parseBodyPlan(std::string_view name, BodyPlan* plan);

using BoneLengths = std::array<double, kNumBones>;  // metres, index j-1 for bone parent(j)->j

struct JointInfo {
  const char* name;
  int parent;  // -1 for the root
  // Mirror joint (left <-> right), itself for midline joints.
  int mirror;
};

// The topology table.
const std::array<JointInfo, kNumJoints>& jointTable();
inline int parentOf(int joint) { return jointTable()[joint].parent; }
const char* jointName(int joint);
// Returns the joint index of `name` or -1.
int jointIndex(std::string_view name);

// Joints whose left-right difference defines the facing direction: the hips and the shoulders.
// across = (L_hip - R_hip) + (L_shoulder - R_shoulder); forward = cross(across, up), normalised.
struct FaceJoints {
  int left_hip, right_hip, left_shoulder, right_shoulder;
};
constexpr FaceJoints kFaceJoints{kLeftHip, kRightHip, kLeftShoulder, kRightShoulder};

// Joints that touch the ground during locomotion, per body plan.
// biped: ankles and toes; quadruped: hind feet (joints 10/11) and fore feet (wrists 20/21).
const std::vector<int>& footJoints(BodyPlan plan);

// Unit direction of every bone in the rest pose of a body plan, in the subject frame (faces +Z).
// Index j-1 for bone parent(j)->j. biped: T-pose; quadruped: standing, spine along +Z, legs down.
const std::array<Vec3, kNumBones>& restDirections(BodyPlan plan);

// Rest pose (25 joints) by forward kinematics of the rest directions scaled by `bones`.
// The pelvis sits at x = z = 0 and the whole pose is lifted so that its lowest joint is at y = 0.
// Quadrupeds: the trunk (spine, neck, head) is pitched about the pelvis, within +-35 deg, so that
// fore and hind feet both reach the floor whatever the leg lengths (legs keep their directions).
std::array<Vec3, kNumJoints> restPose(BodyPlan plan, const BoneLengths& bones);

// B(x): bone lengths of one frame of 25 joint positions.
BoneLengths boneLengthsOf(const Vec3* joints25);

// Facing heading (radians, 0 = +Z, positive = turned left) of one frame of 25 joints.
double facingHeading(const Vec3* joints25);

}  // namespace xmogen
