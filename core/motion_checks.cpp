#include "core/motion_checks.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/median.h"
#include "core/motion_metrics.h"
#include "core/vec3.h"

namespace xmogen {

namespace {

constexpr int kEndFrames = 5;  // frames whose median heading stands for a clip's start or end

// facingHeading of every frame, unwrapped so that consecutive frames never differ by more than pi.
std::vector<double> unwrappedHeadings(const MotionClip& clip) {
  std::vector<double> h(clip.frames);
  for (int t = 0; t < clip.frames; ++t) {
    const auto frame = clip.frame(t);
    h[t] = facingHeading(frame.data());
    if (t > 0) {
      double d = h[t] - h[t - 1];
      d -= 2 * kPi * std::round(d / (2 * kPi));
      h[t] = h[t - 1] + d;
    }
  }
  return h;
}

double startHeading(const std::vector<double>& h) {
  const int n = std::min<int>(kEndFrames, static_cast<int>(h.size()));
  return median({h.begin(), h.begin() + n});
}

}  // namespace

double headingChangeDeg(const MotionClip& clip) {
  checkClipShape(clip, "headingChangeDeg");
  const std::vector<double> h = unwrappedHeadings(clip);
  const int n = std::min<int>(kEndFrames, clip.frames);
  const double end = median({h.end() - n, h.end()});
  return (end - startHeading(h)) * 180.0 / kPi;
}

double forwardTravelM(const MotionClip& clip) {
  checkClipShape(clip, "forwardTravelM");
  const double heading = startHeading(unwrappedHeadings(clip));
  // Heading 0 faces +Z; positive turns left (towards +X), as headingOf(forward) = atan2(x, z).
  const double fx = std::sin(heading), fz = std::cos(heading);
  const Vec3 a = clip.joint(0, kPelvis), b = clip.joint(clip.frames - 1, kPelvis);
  return (b.x - a.x) * fx + (b.z - a.z) * fz;
}

int airborneFrames(const MotionClip& clip, BodyPlan plan, double clearance_m) {
  checkClipShape(clip, "airborneFrames");
  if (!(clearance_m >= 0) || !std::isfinite(clearance_m))
    throw std::invalid_argument("airborneFrames: clearance_m is " + std::to_string(clearance_m) +
                                ", expected a finite value >= 0");
  const auto rest = restPose(plan, meanBoneLengths(clip));
  double standing_lowest = rest[0].y;
  for (const Vec3& p : rest) standing_lowest = std::min(standing_lowest, p.y);
  const double scale = std::max(0.0, rest[kPelvis].y) / 1.0;
  const double limit = standing_lowest + clearance_m * scale;
  int airborne = 0;
  for (int t = 0; t < clip.frames; ++t) {
    double lowest = clip.joint(t, 0).y;
    for (int j = 1; j < kNumJoints; ++j) lowest = std::min(lowest, clip.joint(t, j).y);
    airborne += lowest > limit;
  }
  return airborne;
}

}  // namespace xmogen
