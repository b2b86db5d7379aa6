// The glTF bone mesh: one closed octahedron per drawn bone, faces turned outward, bound to the
// bone's parent joint, none for a tailless species' zero-length tail.
#include "core/bone_mesh.h"

#include <catch2/catch.hpp>

#include "export_test_clips.h"

using namespace xmogen;

TEST_CASE("bone mesh: a closed, outward octahedron per drawn bone on its parent joint",
          "[gltf][bone_mesh]") {
  for (const Species* s : test::zooTestSpecies()) {
    INFO(s->id);
    const RestSkeleton rest = restSkeletonOf(s->plan, s->bones);
    const BoneMesh mesh = boneMesh(rest);
    int drawn = 0;
    for (int c = 1; c < kNumJoints; ++c) drawn += rest.bones[c - 1] >= kMinDrawnBoneM ? 1 : 0;
    size_t vertices = 0;
    double volume = 0, expected_volume = 0;
    for (int c = 1; c < kNumJoints; ++c) {
      const double l = rest.bones[c - 1];
      if (l < kMinDrawnBoneM) continue;
      const double r = 0.1 * l;  // two pyramids on a square of diagonal 2r: (1/3) * 2 r^2 * l
      expected_volume += 2 * r * r * l / 3;
    }
    for (int part = 0; part < kNumBodyParts; ++part) {
      const BoneMeshPart& p = mesh.parts[part];
      REQUIRE(p.positions.size() % 3 == 0);
      REQUIRE(p.normals.size() == p.positions.size());
      REQUIRE(p.joints.size() == p.positions.size());
      vertices += p.positions.size();
      for (size_t v = 0; v < p.positions.size(); v += 3) {
        const Vec3 &a = p.positions[v], &b = p.positions[v + 1], &c = p.positions[v + 2];
        const Vec3 n = cross(b - a, c - a);
        REQUIRE(n.norm() > 0);
        // Counter-clockwise from outside: the winding's normal is the stored one.
        CHECK(dot(n.normalized(), p.normals[v]) == Approx(1).margin(1e-9));
        CHECK(p.joints[v] == p.joints[v + 1]);
        CHECK(p.joints[v] == p.joints[v + 2]);
        // Divergence theorem: the signed volume of a closed, outward surface is its volume.
        volume += dot(a, cross(b, c)) / 6;
      }
      if (part == int(BodyPart::kTail) && !s->has_tail) CHECK(p.positions.empty());
    }
    CHECK(vertices == size_t(drawn) * 8 * 3);
    CHECK(volume == Approx(expected_volume).epsilon(1e-9));
  }
}

TEST_CASE("bone mesh: every bone's tip is its child joint, moved by the parent",
          "[gltf][bone_mesh]") {
  const Species& s = *test::zooTestSpecies()[1];
  const RestSkeleton rest = restSkeletonOf(s.plan, s.bones);
  const BoneMesh mesh = boneMesh(rest);
  int heads = 0, tips = 0;
  for (const BoneMeshPart& p : mesh.parts)
    for (size_t v = 0; v < p.positions.size(); ++v) {
      const int j = p.joints[v];
      if ((p.positions[v] - rest.positions_m[j]).norm() < 1e-12) ++heads;
      for (int c = 1; c < kNumJoints; ++c)
        if (parentOf(c) == j && rest.bones[c - 1] >= kMinDrawnBoneM &&
            (p.positions[v] - rest.positions_m[c]).norm() < 1e-12)
          ++tips;
    }
  int drawn = 0;
  for (int c = 1; c < kNumJoints; ++c) drawn += rest.bones[c - 1] >= kMinDrawnBoneM ? 1 : 0;
  CHECK(heads == drawn * 4);  // four faces of each bone meet at its head, four at its tip
  CHECK(tips == drawn * 4);
}
