// BVH file -> MotionClip in our conventions (DESIGN §2): mapped to 25 joints (bvh_mapping.h),
// metres (units detected from the rig's leg length, or given), y-up, facing +Z at frame 0 with the
// root at x = z = 0, floor at y = 0 (the lowest foot of the clip), resampled to 20 fps, and every
// bone at one length (the rig's median) along the rig's own direction.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "core/bvh_mapping.h"
#include "core/motion_clip.h"

namespace xmogen {

struct BvhImportOptions {
  // Metres per file unit; empty = detect from the leg length (candidates: m, cm, mm, inch, and
  // CMU's 0.056444 m) against `expected_leg_m`.
  std::optional<double> metres_per_unit;
  // Hip-to-ankle length the rig is expected to have, for unit detection; 0 = by body plan
  // (biped 0.85 m, quadruped 0.4 m). Importers pass a species' measured leg when known.
  double expected_leg_m = 0;
  const RigMapping* mapping = nullptr;  // nullptr = best built-in table
};

struct BvhImportReport {
  std::string table;  // mapping used
  BodyPlan plan = BodyPlan::kBiped;
  double metres_per_unit = 1;
  std::string up_axis;  // "+Y", "+Z", ...: the file's up axis before conversion
  double source_fps = 0;
  int source_frames = 0;
  // Largest distance a joint moved when bones were given constant lengths (the rig bends
  // inside one of our bones, e.g. the dog's carpus between elbow and fore paw).
  double max_rigidify_shift_m = 0;
};

// Parses `unit` names: m, cm, mm, in, cmu. Returns false for anything else.
bool parseLengthUnit(const std::string& unit, double* metres_per_unit);

MotionClip importBvh(const std::filesystem::path& path, const BvhImportOptions& options = {},
                     BvhImportReport* report = nullptr);
MotionClip importBvh(const BvhFile& bvh, const std::string& source_name,
                     const BvhImportOptions& options, BvhImportReport* report);

}  // namespace xmogen
