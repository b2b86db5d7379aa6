// Which feet of a clip stand planted in each frame, for the foot-contact markers of both
// previews (the software stick figure and the GL renderer): within 3 cm of the foot's lowest
// height in the clip and slower than 0.3 m/s horizontally (central difference). Stricter than
// core/foot_cleanup.h's detector, so a marked foot visibly stands still.
#pragma once

#include <cstdint>
#include <vector>

#include "core/motion_clip.h"

namespace xmogen {

constexpr double kPlantedHeightM = 0.03;
constexpr double kPlantedSpeedMps = 0.3;

// [k][t]: whether footJoints(plan)[k] is planted at frame t of a clip played at `fps`.
std::vector<std::vector<uint8_t>> plantedFeet(const MotionClip& clip, BodyPlan plan, double fps);

}  // namespace xmogen
