// BVH export of joint-position clips (DESIGN §7). Rotations come from the rotation solver
// (rotation_solver.h) on a rest skeleton fitted to the clip, resampled to the export fps by slerp.
//
// The file: ROOT pelvis with OFFSET 0 0 0 and 6 channels (X/Y/Zposition as absolute world
// positions, then the rotation channels), every other joint with its rest offset from the parent
// and 3 rotation channels, one rotation order for all joints, an End Site below each leaf joint
// (head, toes, fore feet / wrists, tail tip) continuing its bone by a quarter of its length.
// The rest pose (all channels zero, root at its rest position) is the fitted rest skeleton:
// identity rotations, so every joint's frame at rest is the world frame (y-up, facing +Z).
// Euler angles (degrees) are unwrapped between frames: each frame takes the equivalent angles
// nearest the previous frame's, so curves never jump by 360 deg or flip to the twin solution.
#pragma once

#include <filesystem>
#include <string>

#include "core/bvh_mapping.h"
#include "core/motion_clip.h"

namespace xmogen {

enum class BvhLengthUnit { kMetres, kCentimetres };

struct BvhExportOptions {
  double fps = 30;                     // export frame rate (Frame Time = 1 / fps)
  std::string rotation_order = "ZYX";  // channel order, e.g. "ZYX", "ZXY", "XYZ"
  BvhLengthUnit unit = BvhLengthUnit::kMetres;
};

// Parses "m"/"metres"/"cm"/"centimetres"; false for anything else.
bool parseBvhLengthUnit(const std::string& name, BvhLengthUnit* unit);
// Whether `order` is a rotation order exportBvh takes: a permutation of X, Y, Z ("ZYX", "xzy").
bool isBvhRotationOrder(const std::string& order);

// The BVH text of `clip` (sampled at `clip_fps`). Throws std::invalid_argument for an empty
// clip, fps <= 0, or a rotation order that is not a permutation of X, Y and Z.
std::string bvhText(BodyPlan plan, const MotionClip& clip, double clip_fps,
                    const BvhExportOptions& options = {});

// Writes bvhText(...) atomically (temporary file + rename).
void exportBvh(const std::filesystem::path& path, BodyPlan plan, const MotionClip& clip,
               double clip_fps, const BvhExportOptions& options = {});

// Joint-name table for BVH files that use our own joint names (files this exporter wrote), for
// importBvh's `mapping` option; the body plan cannot be read from the names, so it is given.
RigMapping xmogenRigMapping(BodyPlan plan);

}  // namespace xmogen
