// Physical plausibility measures of a clip, shared by the zoo's tests, importers' checks and
// (later) the evaluation's foot-skating and penetration metrics.
#pragma once

#include <vector>

#include "core/motion_clip.h"

namespace xmogen {

struct MotionQuality {
  double max_penetration_m = 0;     // deepest any joint goes below y = 0
  double max_bone_std_m = 0;        // largest per-bone standard deviation of length over time
  double max_joint_step_m = 0;      // largest distance any joint moves between two frames
  double max_contact_slide_m = 0;   // largest horizontal step of a foot joint in contact
  double mean_contact_slide_m = 0;  // mean horizontal step of foot joints in contact
  double skating_share = 0;         // share of contact steps sliding more than 1 cm / frame
  int contact_steps = 0;            // number of (foot, frame-pair) steps judged in contact
};

// A foot joint is in contact over a frame pair when, in both frames, it is within
// `contact_height_m` of the lowest height that joint reaches in the clip, and its vertical speed
// is below 1 cm/frame (this ignores heel strike and toe-off, where the joint is lifting). Only
// foot joints that come down near the clip's floor are judged: a foot held up for the whole clip
// (a hop's free leg) or a joint that stays above the ground (a rig whose fore paw joint sits
// 7 cm up) has no contacts.
MotionQuality measureMotionQuality(const MotionClip& clip, const std::vector<int>& foot_joints,
                                   double contact_height_m = 0.01);

}  // namespace xmogen
