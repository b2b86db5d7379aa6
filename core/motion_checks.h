// What a prompt asked for, measured on a clip: how far the body turned, how far it travelled
// forward, whether it left the floor. The demo's test (issue 6) judges generated motions with
// these ("turns left" turns left by at least 45 degrees, "jumps" leaves the floor, "walks forward"
// travels more than 1 m), and they are plain enough for a user to check a take by hand.
#pragma once

#include "core/motion_clip.h"
#include "core/skeleton.h"

namespace xmogen {

// Net heading change from the first to the last frame, degrees, positive = turned left
// (counter-clockwise seen from above, as ActionSpec::turn_deg). The facing heading
// (facingHeading) is unwrapped frame to frame, so a turn of 270 degrees reads 270, not -90, and
// the ends are medians over the first and last 5 frames (fewer in a short clip) so that one
// frame's sway does not count as a turn. Throws std::invalid_argument for an empty or malformed
// clip.
double headingChangeDeg(const MotionClip& clip);

// Ground distance the root (pelvis) travelled along the direction the body faced at the start
// (the median heading of the first 5 frames): the projection of the last frame's ground position
// minus the first's, metres; negative when it went backwards. A walk that then turns still counts
// the part done before the turn (and the projection of what came after). Throws like
// headingChangeDeg.
double forwardTravelM(const MotionClip& clip);

// Frames in which the whole body is off the floor: the lowest joint is higher than the body's
// standing lowest height (the lowest joint of restPose() for the clip's mean bone lengths: 0 for
// a toe, an ankle's height for a rig without toes) by more than `clearance_m` times the standing
// pelvis height / 1 m (so a cat and an elephant are judged on their own scale, as footSkating
// does). The default 0.03 is 3 cm for an adult man: a jump clears it, walking and running keep
// a foot down. Throws like headingChangeDeg, and for clearance_m < 0.
int airborneFrames(const MotionClip& clip, BodyPlan plan, double clearance_m = 0.03);

}  // namespace xmogen
