#include "core/planted_feet.h"

#include <algorithm>
#include <cmath>

namespace xmogen {

std::vector<std::vector<uint8_t>> plantedFeet(const MotionClip& clip, BodyPlan plan, double fps) {
  std::vector<std::vector<uint8_t>> planted;
  const double dt = 1.0 / fps;
  for (int j : footJoints(plan)) {
    double lowest = 1e300;
    for (int t = 0; t < clip.frames; ++t) lowest = std::min(lowest, clip.joint(t, j).y);
    std::vector<uint8_t> row(static_cast<size_t>(clip.frames), 0);
    for (int t = 0; t < clip.frames; ++t) {
      const int a = std::max(0, t - 1), b = std::min(clip.frames - 1, t + 1);
      const Vec3 d = clip.joint(b, j) - clip.joint(a, j);
      const double speed = b > a ? std::hypot(d.x, d.z) / ((b - a) * dt) : 0.0;
      row[t] = clip.joint(t, j).y <= lowest + kPlantedHeightM && speed < kPlantedSpeedMps;
    }
    planted.push_back(std::move(row));
  }
  return planted;
}

}  // namespace xmogen
