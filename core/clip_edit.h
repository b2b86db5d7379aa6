// Clip surgery for inpainting and transitions (DESIGN §4 Inference): the generator produces a
// whole clip; these put it together with what the user keeps.
//  - pasteIntoMask: frames outside the mask are the original's, bit for bit; the generated frames
//    inside are moved rigidly (yaw + ground translation) so their root meets the original's just
//    before the mask, and the remaining mismatch at the far edge is spread over the mask so the
//    root also meets the original just after it.
//  - withBoneLengths: the same motion (every bone's direction) with other bone lengths, per frame
//    (a transition between two species grows the bones smoothly from A's to B's).
#pragma once

#include <vector>

#include "core/motion_clip.h"

namespace xmogen {

// Frames [first, last] inclusive, 0 <= first <= last < frames.
struct FrameRange {
  int first = 0, last = 0;
  int size() const { return last - first + 1; }
};

// Requires original.frames == generated.frames and a valid range (std::invalid_argument
// otherwise, naming what is wrong).
MotionClip pasteIntoMask(const MotionClip& original, const MotionClip& generated,
                         const FrameRange& mask);

// `lengths` has one entry per frame (std::invalid_argument otherwise). The pelvis stays where it
// is; each joint is placed from its parent along the clip's own bone direction.
MotionClip withBoneLengths(const MotionClip& clip, const std::vector<BoneLengths>& lengths);

// The clip moved rigidly on the ground (turned about the vertical axis and slid) so that its
// frame `frame` has the pelvis ground position and facing of `target`'s frame `target_frame`.
// Heights are untouched. Requires valid frame indices (std::invalid_argument otherwise).
MotionClip alignedTo(const MotionClip& clip, int frame, const MotionClip& target, int target_frame);

// Frames [first, last] of a clip, inclusive (std::invalid_argument for a bad range).
MotionClip clipFrames(const MotionClip& clip, const FrameRange& range);

// `a` then `b` (b's frames appended as they are).
MotionClip concatClips(const MotionClip& a, const MotionClip& b);

// Bone lengths easing from `a` to `b` over `frames` frames (smoothstep), for transitions.
std::vector<BoneLengths> blendBoneLengths(const BoneLengths& a, const BoneLengths& b, int frames);

}  // namespace xmogen
