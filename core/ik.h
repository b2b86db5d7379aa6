// Analytic two-bone inverse kinematics (hip-knee-ankle, shoulder-elbow-wrist). Lengths are kept
// exactly, which is what keeps bone lengths constant in synthesised clips.
#pragma once

#include "core/vec3.h"

namespace xmogen {

struct TwoBoneResult {
  Vec3 mid;      // knee / elbow
  Vec3 end;      // ankle / wrist; equals the target when reachable
  bool reached;  // false when the target was out of reach (the chain is then fully stretched
                 // or fully folded toward it)
};

// Places the middle joint of the chain root -> mid -> end (bone lengths `upper`, `lower`) so that
// the end reaches `target`, bending toward `pole` (a direction, e.g. forward for a human knee).
// Unreachable targets are clamped to the reachable shell along the root->target direction;
// a target on the root is resolved along -pole.
TwoBoneResult solveTwoBone(const Vec3& root, double upper, double lower, const Vec3& target,
                           const Vec3& pole);

}  // namespace xmogen
