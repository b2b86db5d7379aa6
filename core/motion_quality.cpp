#include "core/motion_quality.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace xmogen {

MotionQuality measureMotionQuality(const MotionClip& clip, const std::vector<int>& foot_joints,
                                   double contact_height_m) {
  MotionQuality q;
  if (clip.frames == 0) return q;
  // Penetration and steps.
  for (int t = 0; t < clip.frames; ++t) {
    for (int j = 0; j < kNumJoints; ++j) {
      const Vec3 p = clip.joint(t, j);
      q.max_penetration_m = std::max(q.max_penetration_m, -p.y);
      if (t > 0)
        q.max_joint_step_m = std::max(q.max_joint_step_m, (p - clip.joint(t - 1, j)).norm());
    }
  }
  // Bone-length spread.
  for (int j = 1; j < kNumJoints; ++j) {
    double sum = 0, sum_sq = 0;
    for (int t = 0; t < clip.frames; ++t) {
      const double l = (clip.joint(t, j) - clip.joint(t, parentOf(j))).norm();
      sum += l;
      sum_sq += l * l;
    }
    const double mean = sum / clip.frames;
    q.max_bone_std_m =
        std::max(q.max_bone_std_m, std::sqrt(std::max(0.0, sum_sq / clip.frames - mean * mean)));
  }
  // Foot contact slide. A foot joint is judged only if it comes down near the clip's floor at
  // some point: within 15% of the pelvis height of the lowest foot joint (a hop's free foot, or a
  // fore paw whose joint sits above the ground, is never "planted").
  double global_floor = std::numeric_limits<double>::infinity(), pelvis_sum = 0;
  std::vector<double> joint_floor(foot_joints.size(), std::numeric_limits<double>::infinity());
  for (size_t k = 0; k < foot_joints.size(); ++k) {
    for (int t = 0; t < clip.frames; ++t)
      joint_floor[k] = std::min(joint_floor[k], clip.joint(t, foot_joints[k]).y);
    global_floor = std::min(global_floor, joint_floor[k]);
  }
  for (int t = 0; t < clip.frames; ++t) pelvis_sum += clip.joint(t, kPelvis).y;
  const double eligible_band = 0.15 * std::max(0.0, pelvis_sum / clip.frames - global_floor);
  double slide_sum = 0;
  int skating = 0;
  for (size_t k = 0; k < foot_joints.size(); ++k) {
    const int j = foot_joints[k];
    if (joint_floor[k] - global_floor > eligible_band) continue;
    const double floor_y = std::max(joint_floor[k], 0.0);
    for (int t = 1; t < clip.frames; ++t) {
      const Vec3 a = clip.joint(t - 1, j), b = clip.joint(t, j);
      const bool low = a.y - floor_y < contact_height_m && b.y - floor_y < contact_height_m;
      if (!low || std::abs(b.y - a.y) > 0.01) continue;
      const double slide = std::hypot(b.x - a.x, b.z - a.z);
      q.max_contact_slide_m = std::max(q.max_contact_slide_m, slide);
      slide_sum += slide;
      skating += slide > 0.01;
      ++q.contact_steps;
    }
  }
  if (q.contact_steps > 0) {
    q.mean_contact_slide_m = slide_sum / q.contact_steps;
    q.skating_share = static_cast<double>(skating) / q.contact_steps;
  }
  return q;
}

}  // namespace xmogen
