// Unit quaternions (w, x, y, z) in double precision: the rotation type of the importers, the
// rotation solver and the exporters. Hamilton convention, right-handed, q * v * q^-1 rotates v.
#pragma once

#include <cmath>

#include "core/vec3.h"

namespace xmogen {

struct Quat {
  double w = 1, x = 0, y = 0, z = 0;

  constexpr Quat() = default;
  constexpr Quat(double w_, double x_, double y_, double z_) : w(w_), x(x_), y(y_), z(z_) {}

  static Quat fromAxisAngle(const Vec3& unit_axis, double angle_rad) {
    const double s = std::sin(angle_rad / 2);
    return {std::cos(angle_rad / 2), unit_axis.x * s, unit_axis.y * s, unit_axis.z * s};
  }
  // Shortest rotation taking unit vector `from` onto unit vector `to`. Opposite vectors rotate
  // by 180 deg about an axis perpendicular to `from`.
  static Quat fromTo(const Vec3& from, const Vec3& to);

  Quat operator*(const Quat& o) const {
    return {w * o.w - x * o.x - y * o.y - z * o.z, w * o.x + x * o.w + y * o.z - z * o.y,
            w * o.y - x * o.z + y * o.w + z * o.x, w * o.z + x * o.y - y * o.x + z * o.w};
  }
  Quat conjugate() const { return {w, -x, -y, -z}; }
  Quat operator-() const { return {-w, -x, -y, -z}; }
  double dot(const Quat& o) const { return w * o.w + x * o.x + y * o.y + z * o.z; }
  double norm() const { return std::sqrt(w * w + x * x + y * y + z * z); }
  Quat normalized() const {
    const double n = norm();
    return n > 0 ? Quat{w / n, x / n, y / n, z / n} : Quat{};
  }
  Vec3 rotate(const Vec3& v) const {
    // v + 2 * cross(q.xyz, cross(q.xyz, v) + w * v)
    const Vec3 u{x, y, z};
    return v + cross(u, cross(u, v) + v * w) * 2.0;
  }
  // Rotation angle in [0, pi].
  double angle() const { return 2 * std::atan2(Vec3{x, y, z}.norm(), std::abs(w)); }
};

// Spherical interpolation along the shorter arc.
Quat slerp(const Quat& a, const Quat& b, double t);

// Elementary rotation about a principal axis: axis 0 = X, 1 = Y, 2 = Z.
inline Quat axisRotation(int axis, double angle_rad) {
  const Vec3 a = axis == 0 ? Vec3{1, 0, 0} : axis == 1 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
  return Quat::fromAxisAngle(a, angle_rad);
}

// Intrinsic Euler angles as BVH writes them: for the order "ZXY" (axes[] = {2, 0, 1}) the
// rotation is Rz(a0) * Rx(a1) * Ry(a2).
Quat quatFromEuler(const int axes[3], const double angles_rad[3]);
// Inverse of quatFromEuler for the same axis order (all three axes distinct). Returns the
// solution nearest to `previous_rad` when given, modulo 2 pi (continuous Euler curves).
void eulerFromQuat(const Quat& q, const int axes[3], double angles_rad[3],
                   const double* previous_rad = nullptr);

}  // namespace xmogen
