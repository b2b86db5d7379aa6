// Time resampling of joint-position clips (importers bring any fps to 20; exporters go to the
// user's 24/30/60). Linear interpolation between neighbouring frames; the last frame is kept
// whenever the new frame grid reaches it.
#pragma once

#include <vector>

#include "core/motion_clip.h"

namespace xmogen {

// Positions as frames x joints (any joint count), sampled at `src_fps`, resampled to `dst_fps`.
// Output frames: floor((frames - 1) * dst_fps / src_fps) + 1.
std::vector<std::vector<Vec3>> resampleFrames(const std::vector<std::vector<Vec3>>& frames,
                                              double src_fps, double dst_fps);

MotionClip resampleClip(const MotionClip& clip, double src_fps, double dst_fps);

}  // namespace xmogen
