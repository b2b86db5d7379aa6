#include "core/motion_metrics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace xmogen {

void checkClipShape(const MotionClip& clip, const char* metric) {
  if (clip.frames <= 0)
    throw std::invalid_argument(std::string(metric) + ": the clip has no frames");
  const size_t expected = static_cast<size_t>(clip.frames) * kNumJoints * 3;
  if (clip.xyz.size() != expected)
    throw std::invalid_argument(std::string(metric) + ": the clip's xyz holds " +
                                std::to_string(clip.xyz.size()) + " floats, expected frames (" +
                                std::to_string(clip.frames) +
                                ") * 25 * 3 = " + std::to_string(expected));
}

BoneLengths meanBoneLengths(const MotionClip& clip) {
  BoneLengths mean{};
  for (int t = 0; t < clip.frames; ++t) {
    const auto frame = clip.frame(t);
    const BoneLengths b = boneLengthsOf(frame.data());
    for (int i = 0; i < kNumBones; ++i) mean[i] += b[i] / clip.frames;
  }
  return mean;
}

double rootRelativeJointError(const MotionClip& estimate, const MotionClip& truth, int offset,
                              const BoneLengths& reference) {
  checkClipShape(estimate, "rootRelativeJointError (estimate)");
  checkClipShape(truth, "rootRelativeJointError (truth)");
  const int frames = std::min(estimate.frames, truth.frames - offset);
  if (offset < 0 || frames < 1)
    throw std::invalid_argument("rootRelativeJointError: offset " + std::to_string(offset) +
                                " leaves no frame in common (estimate " +
                                std::to_string(estimate.frames) + " frames, truth " +
                                std::to_string(truth.frames) + ")");
  std::vector<int> joints;
  for (int i = 0; i < kNumBones; ++i)
    if (std::isfinite(reference[i]) && reference[i] > 0) joints.push_back(i + 1);
  if (joints.empty())
    throw std::invalid_argument("rootRelativeJointError: the reference has no bone longer than 0");
  double sum = 0;
  for (int t = 0; t < frames; ++t) {
    const Vec3 root_e = estimate.joint(t, kPelvis), root_t = truth.joint(t + offset, kPelvis);
    for (int j : joints) {
      const Vec3 e = estimate.joint(t, j), g = truth.joint(t + offset, j);
      const double dx = (e.x - root_e.x) - (g.x - root_t.x);
      const double dy = (e.y - root_e.y) - (g.y - root_t.y);
      const double dz = (e.z - root_e.z) - (g.z - root_t.z);
      sum += std::sqrt(dx * dx + dy * dy + dz * dz);
    }
  }
  return sum / (static_cast<double>(frames) * static_cast<double>(joints.size()));
}

double meanBoneLengthError(const MotionClip& clip, const BoneLengths& reference) {
  checkClipShape(clip, "meanBoneLengthError");
  int existing = 0;
  for (int i = 0; i < kNumBones; ++i) {
    if (!std::isfinite(reference[i]) || reference[i] < 0)
      throw std::invalid_argument("meanBoneLengthError: reference bone " + std::to_string(i + 1) +
                                  " (" + jointName(i + 1) + ") is " + std::to_string(reference[i]) +
                                  ", expected a finite length >= 0");
    existing += reference[i] > 0;
  }
  if (existing == 0)
    throw std::invalid_argument("meanBoneLengthError: the reference has no bone longer than 0");
  double sum = 0;
  for (int t = 0; t < clip.frames; ++t) {
    const auto frame = clip.frame(t);
    const BoneLengths b = boneLengthsOf(frame.data());
    // Bones the species lacks (tail joints sitting on the pelvis) are not part of its body.
    for (int i = 0; i < kNumBones; ++i)
      if (reference[i] > 0) sum += std::abs(b[i] - reference[i]);
  }
  return sum / (static_cast<double>(clip.frames) * existing);
}

FootSkating footSkating(const MotionClip& clip, BodyPlan plan, double fps) {
  checkClipShape(clip, "footSkating");
  if (!(fps > 0) || !std::isfinite(fps))
    throw std::invalid_argument("footSkating: fps is " + std::to_string(fps) +
                                ", expected a finite value > 0");
  FootSkating result;
  if (clip.frames < 2) return result;
  // The clip's own body (its mean bones) sets both the size scale and each foot joint's standing
  // height, so an ankle or a raised paw joint is judged against where it stands, not against 0.
  const auto rest = restPose(plan, meanBoneLengths(clip));
  const double scale = std::max(0.0, rest[kPelvis].y) / kSkatingReferencePelvisHeightM;
  const double contact_height = kContactHeightM * scale;
  const double skating_speed = kSkatingSpeedMps * scale;
  double speed_sum = 0;
  int skating = 0;
  for (int j : footJoints(plan)) {
    const double limit = rest[j].y + contact_height;
    for (int t = 0; t + 1 < clip.frames; ++t) {
      const Vec3 a = clip.joint(t, j), b = clip.joint(t + 1, j);
      if (!(a.y < limit && b.y < limit)) continue;
      const double speed = std::hypot(b.x - a.x, b.z - a.z) * fps;
      speed_sum += speed;
      skating += speed > skating_speed;
      ++result.contact_frames;
    }
  }
  if (result.contact_frames > 0) {
    result.mean_contact_speed_mps = speed_sum / result.contact_frames;
    result.skating_share = static_cast<double>(skating) / result.contact_frames;
  }
  return result;
}

double floorPenetration(const MotionClip& clip) {
  checkClipShape(clip, "floorPenetration");
  double sum = 0;
  for (int t = 0; t < clip.frames; ++t) {
    double lowest = clip.joint(t, 0).y;
    for (int j = 1; j < kNumJoints; ++j) lowest = std::min(lowest, clip.joint(t, j).y);
    sum += std::max(0.0, -lowest);
  }
  return sum / clip.frames;
}

}  // namespace xmogen
