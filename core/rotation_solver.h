// Joint positions -> joint rotations: what glTF and BVH export need (DESIGN §7). A clip of 25
// joint positions becomes, for a rest skeleton, one parent-relative rotation per joint per frame
// plus the root translation, such that forward kinematics reproduces the positions.
//
// Rest skeleton (the bind pose every rotation refers to): the body plan's rest directions
// (restPose) scaled by the clip's own bone lengths (median per bone over all frames). At a
// branching joint (pelvis: hips, spine, tail; spine3: neck, collars) the siblings keep the angles
// between them that the clip has, because no rotation of the parent can change those angles:
// their rest directions are the clip's own configuration, averaged over frames in the parent's
// frame and turned by least squares onto the body plan's directions, so the rest pose still
// looks like the T-pose / standing pose. Every rest rotation is the identity: a joint's frame at
// rest is the world frame, so rest offsets are plain vectors in metres.
//
// Rotations: joint j's global rotation G_j turns the rest offsets of j's children onto their
// animated directions; the local rotation is G_parent^-1 G_j.
//  - Branching joints: the full rotation from all child bones (weighted by length) by Horn's
//    quaternion least-squares fit; it is well-defined when two children are not collinear.
//  - One child: the swing that aligns the bone in the parent's frame. Twist about the bone is
//    carried over from the previous frame (parallel transport: the minimal rotation from the
//    previous frame's bone frame), then relaxed towards the zero-twist swing from rest by at most
//    kTwistRelaxDegPerFrame, so twist stays continuous and does not drift over long clips.
//  - Leaves (head, feet, wrists, tail tip) and joints whose bones have zero length (the tail of a
//    tailless species): local identity.
//  - Quaternions are sign-continuous over time (q or -q, whichever is nearer the previous frame).
// The root (pelvis) rotation comes from its children (hips, spine, tail); its yaw therefore
// follows the hips. A branching joint whose children are collinear in a frame falls back to the
// one-child rule on its longest bone; a pelvis degenerate on the first frame takes its yaw from
// the facing direction (facingHeading), later frames continue from the previous one.
#pragma once

#include <array>
#include <vector>

#include "core/motion_clip.h"
#include "core/quat.h"

namespace xmogen {

// Twist relaxation towards the zero-twist swing, degrees per frame (far from the swing's
// singularity; faded out as the bone turns more than 120 deg away from its rest direction).
constexpr double kTwistRelaxDegPerFrame = 3.0;

struct RestSkeleton {
  BodyPlan plan = BodyPlan::kBiped;
  BoneLengths bones{};                       // metres, index j-1 for bone parent(j)->j
  std::array<Vec3, kNumBones> directions{};  // unit rest direction of every bone (world frame)
  // Offset of every joint from its parent at rest, metres; [0] is the pelvis rest position
  // (x = z = 0, lowest joint of the rest pose at y = 0).
  std::array<Vec3, kNumJoints> offsets_m{};
  std::array<Vec3, kNumJoints> positions_m{};  // rest pose, global
};

// Rest skeleton for the body plan, fitted to the clips (bone lengths: median over all frames of
// all clips; sibling angles at branching joints: the clips' own). Throws std::invalid_argument
// when no clip has a frame.
RestSkeleton fitRestSkeleton(BodyPlan plan, const std::vector<const MotionClip*>& clips);
// The body plan's rest pose (restPose) for given bone lengths, with no fitting.
RestSkeleton restSkeletonOf(BodyPlan plan, const BoneLengths& bones);

// Solved motion: per frame, one local rotation per joint and the root translation.
struct JointRotations {
  int frames = 0;
  std::vector<Vec3> root_m;                         // pelvis position per frame, metres
  std::vector<std::array<Quat, kNumJoints>> local;  // unit, parent-relative, sign-continuous
};

JointRotations solveRotations(const MotionClip& clip, const RestSkeleton& rest);

// Global joint positions of one frame: P_j = P_parent + G_parent * offset_j.
std::array<Vec3, kNumJoints> forwardKinematics(const RestSkeleton& rest,
                                               const std::array<Quat, kNumJoints>& local,
                                               const Vec3& root_m);
MotionClip forwardKinematics(const RestSkeleton& rest, const JointRotations& rotations);

// Time resampling of solved motion: rotations by slerp, the root translation linearly, on the
// grid of resampleFrames (floor((frames - 1) * dst / src) + 1 frames). Bones stay rigid between
// source frames; positions at source frame times are unchanged. Keeps sign continuity.
JointRotations resampleRotations(const JointRotations& rotations, double src_fps, double dst_fps);

// Flips q(t) to -q(t) wherever that is nearer q(t-1), for every joint.
void makeSignContinuous(JointRotations* rotations);

}  // namespace xmogen
