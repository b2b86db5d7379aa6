#include "core/ik.h"

#include <algorithm>
#include <cmath>

namespace xmogen {

TwoBoneResult solveTwoBone(const Vec3& root, double upper, double lower, const Vec3& target,
                           const Vec3& pole) {
  Vec3 to_target = target - root;
  double dist = to_target.norm();
  Vec3 axis = dist > 1e-12 ? to_target / dist : (-pole).normalized();
  // Keep a sliver away from full extension so the knee direction stays defined and continuous.
  const double max_reach = (upper + lower) * (1.0 - 1e-9);
  const double min_reach = std::abs(upper - lower) * (1.0 + 1e-9) + 1e-12;
  const bool reached = dist <= max_reach && dist >= min_reach;
  dist = std::clamp(dist, min_reach, max_reach);

  // Law of cosines: distance along the axis to the foot of the perpendicular from the mid joint.
  const double a = (upper * upper - lower * lower + dist * dist) / (2.0 * dist);
  const double h = std::sqrt(std::max(0.0, upper * upper - a * a));
  // Bend direction: the pole with its component along the axis removed.
  Vec3 bend = pole - axis * dot(pole, axis);
  if (bend.norm() < 1e-9) {
    // Pole parallel to the chain: pick any perpendicular, deterministically.
    bend = std::abs(axis.y) < 0.9 ? cross(axis, Vec3{0, 1, 0}) : cross(axis, Vec3{1, 0, 0});
  }
  bend = bend.normalized();
  TwoBoneResult r;
  r.mid = root + axis * a + bend * h;
  r.end = root + axis * dist;
  r.reached = reached;
  return r;
}

}  // namespace xmogen
