#include "core/rotation_fit.h"

#include <algorithm>
#include <cmath>

namespace xmogen {

namespace {

// Eigen-decomposition of a symmetric 4x4 matrix by cyclic Jacobi rotations (converges in a few
// sweeps for 4x4; exact enough for 1e-12). Returns eigenvalues; columns of v are eigenvectors.
void jacobiEigen4(double a[4][4], double eig[4], double v[4][4]) {
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) v[i][k] = i == k ? 1 : 0;
  for (int sweep = 0; sweep < 50; ++sweep) {
    double off = 0;
    for (int p = 0; p < 4; ++p)
      for (int q = p + 1; q < 4; ++q) off += a[p][q] * a[p][q];
    if (off < 1e-30) break;
    for (int p = 0; p < 4; ++p) {
      for (int q = p + 1; q < 4; ++q) {
        if (std::abs(a[p][q]) < 1e-300) continue;
        const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        const double t = (theta >= 0 ? 1 : -1) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 4; ++k) {
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 4; ++k) {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 4; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }
  for (int i = 0; i < 4; ++i) eig[i] = a[i][i];
}

}  // namespace

bool fitRotation(const std::vector<Vec3>& from, const std::vector<Vec3>& to,
                 const std::vector<double>& weight, Quat* q) {
  double s[3][3] = {};
  double total = 0;
  for (size_t i = 0; i < from.size(); ++i) {
    const double a[3] = {from[i].x, from[i].y, from[i].z}, b[3] = {to[i].x, to[i].y, to[i].z};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) s[r][c] += weight[i] * a[r] * b[c];
    total += weight[i];
  }
  if (!(total > 0)) return false;
  const double xx = s[0][0], xy = s[0][1], xz = s[0][2], yx = s[1][0], yy = s[1][1], yz = s[1][2],
               zx = s[2][0], zy = s[2][1], zz = s[2][2];
  double n[4][4] = {{xx + yy + zz, yz - zy, zx - xz, xy - yx},
                    {yz - zy, xx - yy - zz, xy + yx, zx + xz},
                    {zx - xz, xy + yx, -xx + yy - zz, yz + zy},
                    {xy - yx, zx + xz, yz + zy, -xx - yy + zz}};
  double eig[4], v[4][4];
  jacobiEigen4(n, eig, v);
  int best = 0;
  for (int i = 1; i < 4; ++i)
    if (eig[i] > eig[best]) best = i;
  double second = -1e300;
  for (int i = 0; i < 4; ++i)
    if (i != best) second = std::max(second, eig[i]);
  // The gap is proportional to the weight of the non-collinear part of the configuration.
  if (eig[best] - second < 1e-6 * total) return false;
  *q = Quat{v[0][best], v[1][best], v[2][best], v[3][best]}.normalized();
  return true;
}

}  // namespace xmogen
