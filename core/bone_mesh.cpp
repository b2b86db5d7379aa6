#include "core/bone_mesh.h"

#include <cmath>

namespace xmogen {

namespace {

constexpr double kWidestAt = 0.1;    // fraction of the length from the head
constexpr double kRadiusPerM = 0.1;  // ring radius per metre of length
constexpr int kRing = 4;             // an octahedron: four ring corners

// A unit vector perpendicular to the unit `axis`: its cross product with the world axis it is
// least aligned with, so that it never degenerates.
Vec3 perpendicular(const Vec3& axis) {
  const double ax = std::abs(axis.x), ay = std::abs(axis.y), az = std::abs(axis.z);
  const Vec3 other = ax <= ay && ax <= az ? Vec3{1, 0, 0}
                     : ay <= az           ? Vec3{0, 1, 0}
                                          : Vec3{0, 0, 1};
  return cross(axis, other).normalized();
}

// Appends triangle (a, b, c), turned so that it faces away from `inside` (a point inside the
// convex bone, so every face's outward normal points away from it).
void addTriangle(const Vec3& a, Vec3 b, Vec3 c, const Vec3& inside, int joint, BoneMeshPart* part) {
  Vec3 n = cross(b - a, c - a).normalized();
  if (dot(n, (a + b + c) / 3.0 - inside) < 0) {
    std::swap(b, c);
    n = -n;
  }
  for (const Vec3& p : {a, b, c}) {
    part->positions.push_back(p);
    part->normals.push_back(n);
    part->joints.push_back(joint);
  }
}

}  // namespace

BoneMesh boneMesh(const RestSkeleton& rest) {
  BoneMesh mesh;
  for (int c = 1; c < kNumJoints; ++c) {
    const int p = parentOf(c);
    const Vec3 head = rest.positions_m[p], tail = rest.positions_m[c];
    const double length = (tail - head).norm();
    if (!(length >= kMinDrawnBoneM)) continue;
    const Vec3 axis = (tail - head) / length;
    const Vec3 u = perpendicular(axis), v = cross(axis, u);
    const Vec3 centre = head + axis * (kWidestAt * length);
    const double radius = kRadiusPerM * length;
    std::array<Vec3, kRing> ring;
    for (int k = 0; k < kRing; ++k) {
      const double angle = 2 * kPi * k / kRing;
      ring[k] = centre + (u * std::cos(angle) + v * std::sin(angle)) * radius;
    }
    BoneMeshPart& part = mesh.parts[static_cast<int>(bodyPartOf(c))];
    for (int k = 0; k < kRing; ++k) {
      const Vec3& a = ring[k];
      const Vec3& b = ring[(k + 1) % kRing];
      addTriangle(head, a, b, centre, p, &part);
      addTriangle(tail, b, a, centre, p, &part);
    }
  }
  return mesh;
}

}  // namespace xmogen
