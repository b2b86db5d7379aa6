// A skeleton given by its bone lengths, from a file: an animator's own rig, a species' measured
// bones, or a T-pose of `xmogen tpose --out FILE.json` edited by hand. Generation then uses
// these bones instead of the CGAE's prediction for the species (MotionRequest::bones).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/skeleton.h"

namespace xmogen {

// The lengths a bone that exists may have, metres (the species table's run 0.007 to 2.0).
constexpr double kMinBoneM = 0.001, kMaxBoneM = 20.0;

// Why `bones` cannot be a skeleton, or "" when it can: every length finite, each of the body's
// bones (joints 1-21) in [kMinBoneM, kMaxBoneM], and the tail's three either all 0 (no tail) or
// all in that range. The species
// table checks its rows with it too. The message names the bone as FIELD[i]:
// "bones[6] (left_ankle) is -0.1; expected > 0".
std::string skeletonBonesProblem(const BoneLengths& bones, const std::string& field = "bones");

// What a bones file holds: the lengths, and whose skeleton it says they are.
struct SkeletonFile {
  BoneLengths bones{};
  std::string species;  // the file's "species"; empty when it names none
};

// Reads a bones file: a JSON object with "bones", an array of kNumBones lengths in metres (index
// j-1 for bone parent(j)->j, DESIGN §2), or the output of `xmogen tpose --out FILE.json`, whose
// first sample's "bones" it takes. Optional: "units" (must be "metres"), "species" (a string),
// "bone_order" (must be this build's, as writeBonesFile writes it: a file of another bone order
// would put every length on the wrong bone). Anything else throws std::runtime_error naming the
// file and the field, and what was expected.
SkeletonFile readSkeletonFile(const std::filesystem::path& path);
BoneLengths readBonesFile(const std::filesystem::path& path);  // readSkeletonFile(path).bones

// The names of the bones in file order: "parent->child" for child joints 1..kNumBones (the
// species table's "bone_order").
std::vector<std::string> boneOrderNames();

// Writes `bones` as a bones file that readSkeletonFile and `xmogen generate --bones` read:
//   {"format": "xmogen-bones", "version": 1, "species": "okapi", "units": "metres",
//    "bone_order": ["pelvis->left_hip", ...], "bones": [24 lengths]}
// Atomically (core/atomic_file.h). Bones that are not a skeleton (skeletonBonesProblem) are
// refused with std::runtime_error naming the file, before anything is written.
void writeBonesFile(const std::filesystem::path& path, const std::string& species,
                    const BoneLengths& bones);

}  // namespace xmogen
