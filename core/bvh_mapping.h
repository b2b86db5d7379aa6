// Maps a BVH rig onto the 25-joint skeleton by joint names (DESIGN §3): built-in tables for the
// rigs in ../shared/realdata (CMU cgspeed, CMU 3dsMax, Character Creator CC_Base_*, the MANN dog,
// 3ds Max Biped "Bip01" rigs such as the Truebones elephant) and common ones (Mixamo, Daz /
// Second Life), or a user table in JSON: {"body_plan": "biped", "joints": {"pelvis": "Hips", ...}}
// with our joint names as keys (core/skeleton.cpp) and the rig's names as values ("Name/end" is
// the End Site below Name).
//
// Rules when a joint is missing from the rig: spine joints are interpolated along the chain
// between pelvis and neck; tails sit on the pelvis; a missing toe takes the ankle's End Site;
// a missing head takes the neck's End Site. Pelvis, hips, knees and ankles are required: a rig
// without them is refused with a message listing what was not found.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "core/bvh.h"
#include "core/skeleton.h"

namespace xmogen {

struct RigMapping {
  std::string name;  // "cmu", "mixamo", ... or the JSON file's path
  BodyPlan plan = BodyPlan::kBiped;
  // Candidate rig joint names per joint of ours (first present wins); empty = not mapped.
  std::array<std::vector<std::string>, kNumJoints> candidates;
};

const std::vector<RigMapping>& builtinRigMappings();
RigMapping loadRigMapping(const std::filesystem::path& json_path);

// Our joint j -> index in bvh.joints, or -1 when interpolated / placed by rule.
struct ResolvedMapping {
  const RigMapping* table = nullptr;
  std::array<int, kNumJoints> source{};
  int matched = 0;  // joints matched by name
};

// Picks the built-in table that matches most joints (ties: table order) and resolves it.
// Throws std::runtime_error naming the file and the required joints that no table found.
ResolvedMapping resolveRigMapping(const BvhFile& bvh, const std::string& source_name,
                                  const RigMapping* forced = nullptr);

// 25-joint positions (file units and axes) of one frame, applying the missing-joint rules.
std::array<Vec3, kNumJoints> mapFrame(const BvhFile& bvh, const ResolvedMapping& m,
                                      const std::vector<Vec3>& global_positions);

}  // namespace xmogen
