#include "core/quat.h"

#include <algorithm>

namespace xmogen {

Quat Quat::fromTo(const Vec3& from, const Vec3& to) {
  const double d = xmogen::dot(from, to);
  if (d < -1 + 1e-12) {
    Vec3 axis = cross(Vec3{1, 0, 0}, from);
    if (axis.norm() < 1e-6) axis = cross(Vec3{0, 1, 0}, from);
    return fromAxisAngle(axis.normalized(), kPi);
  }
  const Vec3 c = cross(from, to);
  return Quat{1 + d, c.x, c.y, c.z}.normalized();
}

Quat slerp(const Quat& a, const Quat& b_in, double t) {
  Quat b = b_in;
  double d = a.dot(b);
  if (d < 0) {
    b = -b;
    d = -d;
  }
  if (d > 0.9995) {
    return Quat{a.w + t * (b.w - a.w), a.x + t * (b.x - a.x), a.y + t * (b.y - a.y),
                a.z + t * (b.z - a.z)}
        .normalized();
  }
  const double theta = std::acos(std::clamp(d, -1.0, 1.0));
  const double s = std::sin(theta);
  const double wa = std::sin((1 - t) * theta) / s, wb = std::sin(t * theta) / s;
  return {wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z};
}

Quat quatFromEuler(const int axes[3], const double angles_rad[3]) {
  return axisRotation(axes[0], angles_rad[0]) * axisRotation(axes[1], angles_rad[1]) *
         axisRotation(axes[2], angles_rad[2]);
}

namespace {

// Rotation matrix element m[r][c] of a unit quaternion.
void toMatrix(const Quat& q, double m[3][3]) {
  const double w = q.w, x = q.x, y = q.y, z = q.z;
  m[0][0] = 1 - 2 * (y * y + z * z);
  m[0][1] = 2 * (x * y - w * z);
  m[0][2] = 2 * (x * z + w * y);
  m[1][0] = 2 * (x * y + w * z);
  m[1][1] = 1 - 2 * (x * x + z * z);
  m[1][2] = 2 * (y * z - w * x);
  m[2][0] = 2 * (x * z - w * y);
  m[2][1] = 2 * (y * z + w * x);
  m[2][2] = 1 - 2 * (x * x + y * y);
}

double nearestEquivalent(double angle, double reference) {
  return angle + 2 * kPi * std::round((reference - angle) / (2 * kPi));
}

}  // namespace

void eulerFromQuat(const Quat& q, const int axes[3], double out[3], const double* previous) {
  // R = R_i(a) R_j(b) R_k(c) with (i, j, k) a permutation of (0, 1, 2) and parity s = +1 for
  // cyclic orders (XYZ, YZX, ZXY): R[i][k] = s sin b, a = atan2(-s R[j][k], R[k][k]),
  // c = atan2(-s R[i][j], R[i][i]).
  double m[3][3];
  toMatrix(q.normalized(), m);
  const int i = axes[0], j = axes[1], k = axes[2];
  const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  const double sb = std::clamp(s * m[i][k], -1.0, 1.0);
  double a, b = std::asin(sb), c;
  if (std::abs(sb) < 1 - 1e-9) {
    a = std::atan2(-s * m[j][k], m[k][k]);
    c = std::atan2(-s * m[i][j], m[i][i]);
  } else {
    // Gimbal lock: only a combination of a and c is defined. Keep c where it was and solve a
    // from M = R * R_k(c)^T = R_i(a) R_j(b), whose j-th column is R_i(a) e_j.
    c = previous ? previous[2] : 0.0;
    double mk[3][3];
    toMatrix(axisRotation(k, -c), mk);
    double col_j[3] = {0, 0, 0};  // (R * R_k(-c)) e_j
    for (int r = 0; r < 3; ++r)
      for (int n = 0; n < 3; ++n) col_j[r] += m[r][n] * mk[n][j];
    a = std::atan2(s * col_j[k], col_j[j]);
  }
  out[0] = a;
  out[1] = b;
  out[2] = c;
  if (!previous) return;
  // (a, b, c) and (a + pi, pi - b, c + pi) are the same rotation: take the one nearer the
  // previous frame, each angle unwrapped by whole turns.
  const double alt[3] = {a + kPi, kPi - b, c + kPi};
  double near0[3], near1[3], d0 = 0, d1 = 0;
  for (int n = 0; n < 3; ++n) {
    near0[n] = nearestEquivalent(out[n], previous[n]);
    near1[n] = nearestEquivalent(alt[n], previous[n]);
    d0 += std::abs(near0[n] - previous[n]);
    d1 += std::abs(near1[n] - previous[n]);
  }
  for (int n = 0; n < 3; ++n) out[n] = d1 < d0 ? near1[n] : near0[n];
}

}  // namespace xmogen
