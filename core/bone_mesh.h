// A mesh of the rest skeleton's bones for the glTF export: one octahedral bone per drawn segment
// (the shape Blender draws bones with: widest a tenth of the way from the head, a tenth of the
// length wide), each bound wholly to the joint that turns it. An armature alone shows nothing in
// the viewers that draw only meshes (three.js scenes, most glTF viewers) and some game engines
// import no skeleton without a skinned mesh; with this the file plays as it is.
#pragma once

#include <array>
#include <vector>

#include "core/body_parts.h"
#include "core/rotation_solver.h"
#include "core/vec3.h"

namespace xmogen {

// Triangles of one body part, unindexed: vertex 3k, 3k+1, 3k+2 is triangle k, counter-clockwise
// seen from outside, with its face normal (flat shading).
struct BoneMeshPart {
  std::vector<Vec3> positions;  // rest pose, metres, world frame
  std::vector<Vec3> normals;    // unit, outward
  std::vector<int> joints;      // the joint each vertex moves with
};

struct BoneMesh {
  std::array<BoneMeshPart, kNumBodyParts> parts;  // by BodyPart; a part may be empty (no tail)
};

// The bone parent(c) -> c of every joint c whose rest bone is at least kMinDrawnBoneM long,
// coloured by c's part (bodyPartOf) and bound to parent(c): the joint whose rotation carries c.
BoneMesh boneMesh(const RestSkeleton& rest);

}  // namespace xmogen
