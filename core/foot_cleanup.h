// Foot planting for generated motion (DESIGN §4 Inference; on by default in the CLI): find where
// each foot stands, hold it still on the floor there with two-bone IK on its leg, and carry the
// correction smoothly through the swing to the next footfall, so nothing pops. Apart from the
// grounding below (one vertical shift of the whole clip), the root and everything above the legs
// stay untouched; bone lengths are kept exactly.
//
// Why the detector is relative: a generated stance foot is never still. Its decoded position
// jitters by a centimetre or two per frame (0.3-1.5 m/s at 20 fps) while a swinging foot moves
// at two to three times the body's speed, so a fixed speed threshold either misses every stance
// or takes swings for stances. A foot is planted while it is near the floor and slower than both
// an absolute floor speed and a share of the body's own speed; thresholds scale with the pelvis
// height, like the skating metric's (core/motion_metrics.h), so a cat and an elephant are judged
// alike. Between two footfalls the foot clears the floor (see lowestHeights in the .cpp), higher
// in a trot or gallop, as the zoo's gaits lift; a four-legged body's paw is above the contact
// band from the first frame of its swing, so that a foot is either planted or in the air.
//
// At a gallop a generated stance foot moves at half the body's speed or more, so a contact can
// span more ground than any lock can hold. Such a contact is cut down to the frames around its
// slowest one that the leg can hold (that one frame alone if need be), and the rest of it swings
// (trimUnholdable in the .cpp).
//
// First the clip is put on the floor (groundClip): a generated body often stands a centimetre or
// two too low or high as a whole. Lifting only its feet would bend its knees into a crouch, which
// the evaluator reads as another pose; moving the whole body keeps every pose as generated.
#pragma once

#include "core/motion_clip.h"
#include "core/skeleton.h"

namespace xmogen {

struct FootCleanupOptions {
  // Shift the clip vertically onto the floor first (groundClip). Off for a clip that is pasted
  // into frames it must join without a step (edit, transition).
  bool ground = true;
  // Lengths and speeds are for a body whose pelvis stands 1 m high; they scale with the clip's
  // own pelvis height (restPose of its mean bones).
  double contact_height = 0.05;    // above the joint's standing height, x pelvis height
  double still_speed = 0.35;       // slower than this is planted (x pelvis height per second)...
  double body_speed_share = 0.8;   // ...or slower than this share of the body's own speed;
  double swing_speed_share = 1.6;  // a swing starts above this share of it (and twice still_speed)
  int min_contact_frames = 2;      // shorter touches are not detected (a gallop stands 2 frames)
  int max_gap_frames = 2;          // a contact broken for at most this many frames...
  double same_place = 0.05;        // ...with the foot back within this (x pelvis height) is one
  int blend_frames = 3;            // frames over which the first / last lock fades in / out
  double max_shift = 0.3;          // a foot is moved at most this x its leg's length sideways
  double swing_lift = 0.08;        // a swing between two contacts clears the floor by this...
  double full_step = 0.15;         // ...when the foot moves this far; a shorter step lifts less
};

struct FootCleanupReport {
  int contacts = 0;             // planted segments locked
  double max_foot_shift_m = 0;  // largest distance a foot joint was moved
  double max_root_shift_m = 0;  // always 0: the root is never moved but for the grounding:
  double ground_shift_m = 0;    // the whole clip moved up by this (down if < 0) onto the floor
  int unreachable_frames = 0;   // frames where a leg could not reach its target (kept short)
};

// The clip moved vertically, as a whole, so that its lowest foot joint (against that joint's
// standing height in restPose of its mean bones) is at or below the floor in 30% of its frames.
// Some foot is down in more frames than that in nearly every motion, a gallop with its suspension
// or a few jumps included, so that frame's lowest foot is a standing one; the airborne frames and
// a dip through the floor in a few frames do not move the clip. `shift_m` gets the move (up > 0).
MotionClip groundClip(const MotionClip& clip, BodyPlan plan, double* shift_m = nullptr);

MotionClip cleanFootContacts(const MotionClip& clip, BodyPlan plan,
                             const FootCleanupOptions& options = {},
                             FootCleanupReport* report = nullptr);

}  // namespace xmogen
