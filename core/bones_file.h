// A skeleton given by its bone lengths, from a file: an animator's own rig, a species' measured
// bones, or a T-pose of `xmogen tpose --out FILE.json` edited by hand. Generation then uses
// these bones instead of the CGAE's prediction for the species (MotionRequest::bones).
#pragma once

#include <filesystem>
#include <string>

#include "core/skeleton.h"

namespace xmogen {

// Why `bones` cannot be a skeleton, or "" when it can: every length finite, each of the body's
// bones (joints 1-21) > 0, and the tail's three either all 0 (no tail) or all > 0. The species
// table checks its rows with it too. The message names the bone as FIELD[i]:
// "bones[6] (left_ankle) is -0.1; expected > 0".
std::string skeletonBonesProblem(const BoneLengths& bones, const std::string& field = "bones");

// Reads a bones file: a JSON object with "bones", an array of kNumBones lengths in metres (index
// j-1 for bone parent(j)->j, DESIGN §2), or the output of `xmogen tpose --out FILE.json`, whose
// first sample's "bones" it takes. An optional "units" must be "metres". Anything else throws
// std::runtime_error naming the file and the field, and what was expected.
BoneLengths readBonesFile(const std::filesystem::path& path);

}  // namespace xmogen
