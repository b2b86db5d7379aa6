// Joint-position clips on disk: joints/ID.npy as float32 (T, 25, 3). Reading also accepts the
// 22-joint HumanML3D layout (T, 22, 3) and adds the tail chain on the pelvis (bone length 0),
// which is how a tailless subject is stored in our 25-joint skeleton.
#pragma once

#include <filesystem>

#include "core/motion_clip.h"
#include "core/npy.h"

namespace xmogen {

// Throws std::runtime_error naming the file when the shape is not (T, 25, 3) or (T, 22, 3),
// T < 1, or a value is not finite once stored as float32 (a float64 1e300 is refused too).
MotionClip clipFromNpy(const NpyArray& array, const std::filesystem::path& source);
MotionClip readClipNpy(const std::filesystem::path& path);
void writeClipNpy(const std::filesystem::path& path, const MotionClip& clip);

}  // namespace xmogen
