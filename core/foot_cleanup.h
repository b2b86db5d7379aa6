// Foot-contact cleanup for generated motion (DESIGN §4 Inference; on by default in the CLI):
// detect where a foot is planted, hold it still there (horizontally) with two-bone IK on its leg,
// and blend in and out at the ends of each contact. The root and everything above the legs stay
// untouched, bone lengths are kept exactly.
#pragma once

#include "core/motion_clip.h"
#include "core/skeleton.h"

namespace xmogen {

struct FootCleanupOptions {
  // A foot is planted while it stays within this height of its own lowest point in the clip...
  double contact_height_m = 0.03;
  // ...and moves horizontally slower than this (skating generated feet drift slowly; swinging
  // feet move at walking speed or more).
  double contact_speed_mps = 0.3;
  int min_contact_frames = 3;  // shorter touches are left alone
  int blend_frames = 3;        // frames over which the lock fades in and out
};

struct FootCleanupReport {
  int contacts = 0;             // planted segments locked
  double max_foot_shift_m = 0;  // largest distance a foot joint was moved
  double max_root_shift_m = 0;  // always 0: the root is never moved
};

MotionClip cleanFootContacts(const MotionClip& clip, BodyPlan plan,
                             const FootCleanupOptions& options = {},
                             FootCleanupReport* report = nullptr);

}  // namespace xmogen
