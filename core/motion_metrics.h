// Physical evaluation metrics of a clip (issue 5, DESIGN §5): bone-length error against the
// species' reference (MME), foot skating and floor penetration. Plain means over a clip, so the
// evaluation can average them over clips and repeats. core/motion_quality.h holds the zoo's and
// importers' stricter checks (maxima, per-joint floors); these follow the literature's metrics.
#pragma once

#include "core/motion_clip.h"

namespace xmogen {

// Throws std::invalid_argument, the message starting with `what`, for a clip without frames or
// whose xyz does not hold frames * 25 * 3 floats.
void checkClipShape(const MotionClip& clip, const char* what);

// Mean over frames of each bone's length (boneLengthsOf), metres.
BoneLengths meanBoneLengths(const MotionClip& clip);

// MME: mean over frames and existing bones (reference > 0) of |bone length in the frame -
// reference|, metres. Throws std::invalid_argument for an empty or malformed clip, a negative or
// non-finite reference, or a reference with no bone > 0.
double meanBoneLengthError(const MotionClip& clip, const BoneLengths& reference);

// MPJPE of a reconstruction, root-relative: the mean over frames and joints of the distance
// between frame t of `estimate` and frame t + `offset` of `truth`, each frame's joints taken
// relative to its own pelvis, so that a drift of the whole body (root velocities integrated
// over a clip) does not count, only the pose. The joints are those the species has (the bone
// ending there is > 0 in `reference`; the pelvis, 0 by construction, is left out). Over the
// frames both clips have. Metres. Throws std::invalid_argument for malformed clips, a negative
// offset, no frame in common, or a reference with no bone > 0.
double rootRelativeJointError(const MotionClip& estimate, const MotionClip& truth, int offset,
                              const BoneLengths& reference);

// Foot-skating thresholds, the literature's human values (GMD/MDM: toe below 5 cm in both frames of
// a pair, sliding faster than 2.5 cm/frame at 20 fps = 0.5 m/s). The zoo spans rats to elephants,
// so both are scaled geometrically by the body's size: pelvis height / 1 m, the pelvis height being
// that of restPose() for the clip's mean bone lengths (an adult man's is 1.02 m here and gets about
// the literature's thresholds; a domestic cat's 0.28 m gets 14 mm and 0.14 m/s). Geometric rather
// than Froude (sqrt) scaling because a slide is judged against the body's own size on screen.
constexpr double kSkatingReferencePelvisHeightM = 1.0;
constexpr double kContactHeightM = 0.05;  // above the joint's own standing height
constexpr double kSkatingSpeedMps = 0.5;  // horizontal, for the reference body

struct FootSkating {
  double mean_contact_speed_mps = 0;  // mean horizontal foot speed over the contact pairs
  double skating_share = 0;           // share of contact pairs faster than the skating speed
  int contact_frames = 0;             // number of (foot joint, frame pair) contacts judged
};

// Feet = footJoints(plan). A foot joint is in contact over the frame pair (t, t+1) when in both
// frames its height above the floor y = 0 is below its own standing height in restPose() (0 for a
// toe, the foot's height for an ankle, a rig's raised paw joint) plus the scaled contact height;
// its speed over the pair is the horizontal (x, z) displacement * fps. No window smoothing, so a
// hand-built clip's value is exact. A clip of one frame has no pairs (all zero). Throws
// std::invalid_argument for an empty or malformed clip or fps <= 0.
FootSkating footSkating(const MotionClip& clip, BodyPlan plan, double fps = kFps);

// Floor penetration: mean over frames of the depth of the lowest joint below y = 0 (0 when above),
// metres. Throws std::invalid_argument for an empty or malformed clip.
double floorPenetration(const MotionClip& clip);

}  // namespace xmogen
