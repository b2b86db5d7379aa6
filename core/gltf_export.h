// glTF 2.0 binary (.glb) export of joint-position clips (DESIGN §7), written with Debian's
// tinygltf (libtinygltf-dev, linked as a shared library).
//
// What the file holds:
//  - one node per joint (25, named with our joint names: "pelvis", "left_hip", ...), parented as
//    the skeleton table says; rest TRS = translation by the rest offset from the parent (metres;
//    the pelvis node carries the rest pelvis position), identity rotation, unit scale. With
//    identity rest rotations every joint's rest frame is the world frame (y-up, facing +Z), so a
//    rotation key is directly the joint's rotation relative to its parent away from the rest pose;
//  - a skin listing the 25 joints with inverseBindMatrices of the rest pose (translation by minus
//    the rest position): what Blender and three.js import as an armature;
//  - unless options.bone_mesh is off, a mesh of the bones (core/bone_mesh.h) skinned to it, one
//    primitive and material per body part (trunk, left, right, tail, in the previews' colours),
//    on a node "xmogen_bones" at the scene root, so that viewers that draw only meshes show the
//    motion. Without it the skin is used by no mesh (the validator's UNUSED_OBJECT info);
//  - one named animation per take: LINEAR samplers, times in seconds from 0 at the export fps
//    (accessor min/max set), a rotation channel per joint (unit quaternions, sign-continuous over
//    time) and a translation channel on the pelvis (root path, metres).
// Rest skeleton: fitRestSkeleton over all takes together (one armature for the file).
// Resampling: rotations are solved at each take's own fps, then resampled to the export fps by
// slerp (root translation linearly): bones stay rigid between source frames and every source
// frame that lies on the export grid is reproduced exactly.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/motion_clip.h"
#include "core/rotation_solver.h"

namespace xmogen {

struct GltfTake {
  std::string name;        // animation name; empty = "take<N>"
  MotionClip clip;         // joint positions, metres, DESIGN conventions
  double clip_fps = kFps;  // frame rate of `clip`
};

struct GltfExportOptions {
  double fps = 30;        // export frame rate (20, 24, 30, 60, or any > 0)
  bool bone_mesh = true;  // the skinned bone mesh beside the armature
};

// The .glb bytes. Throws std::invalid_argument for no takes, an empty take or fps <= 0, and
// std::runtime_error if tinygltf cannot serialise.
std::string gltfBinary(BodyPlan plan, const std::vector<GltfTake>& takes,
                       const GltfExportOptions& options = {});

// Writes gltfBinary(...) atomically (temporary file + rename).
void exportGltf(const std::filesystem::path& path, BodyPlan plan,
                const std::vector<GltfTake>& takes, const GltfExportOptions& options = {});

}  // namespace xmogen
