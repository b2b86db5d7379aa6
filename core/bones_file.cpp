#include "core/bones_file.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"

namespace xmogen {

namespace {

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string boneName(const std::string& field, int i) {
  return field + "[" + std::to_string(i) + "] (" + jointName(i + 1) + ")";
}

}  // namespace

std::string skeletonBonesProblem(const BoneLengths& bones, const std::string& field) {
  int tail_bones_set = 0;
  for (int i = 0; i < kNumBones; ++i) {
    const double b = bones[i];
    const bool tail = i + 1 >= kTail1;
    if (!std::isfinite(b))
      return boneName(field, i) + " is " + number(b) + "; expected a finite length";
    // A bone that exists is between a rat's toe and twice a giraffe's neck: beyond, the
    // generator's T-pose input and the rotation solver work with numbers no body gives (1e-30
    // and 1e300 metres decoded to NaN).
    if (b > 0 && (b < kMinBoneM || b > kMaxBoneM))
      return boneName(field, i) + " is " + number(b) + " m; expected " + number(kMinBoneM) +
             " to " + number(kMaxBoneM) + " m" + (i + 1 >= kTail1 ? " (or 0: no tail)" : "");
    if (tail) {
      if (b < 0) return boneName(field, i) + " is " + number(b) + "; expected >= 0 (0: no tail)";
      tail_bones_set += b > 0;
    } else if (b <= 0) {
      return boneName(field, i) + " is " + number(b) + "; expected > 0";
    }
  }
  if (tail_bones_set != 0 && tail_bones_set != kNumBones + 1 - kTail1)
    return "the tail's bones (" + boneName(field, kTail1 - 1) + " to " +
           boneName(field, kNumBones - 1) +
           ") are partly 0; expected all three > 0 (a tail) or all 0 (none)";
  return "";
}

SkeletonFile readSkeletonFile(const std::filesystem::path& path) {
  const std::string where = path.string();
  std::error_code ec;
  // A folder opens as a stream on Linux and fails at the first read with the library's words.
  if (std::filesystem::is_directory(path, ec))
    throw std::runtime_error(where + ": is a folder; expected a bones file (JSON)");
  std::ifstream in(path);
  if (!in) throw std::runtime_error(where + ": cannot open the bones file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // syntax, and numbers beyond a double
    throw std::runtime_error(where + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object())
    throw std::runtime_error(where +
                             ": expected a JSON object with \"bones\" (or the output of "
                             "xmogen tpose --out FILE.json)");
  if (j.contains("units") && j["units"] != "metres")
    throw std::runtime_error(where + ": field 'units' is " + j["units"].dump() +
                             "; expected \"metres\"");
  SkeletonFile out;
  if (j.contains("species")) {
    if (!j["species"].is_string())
      throw std::runtime_error(where + ": field 'species' is " + j["species"].dump() +
                               "; expected a string (the species' name)");
    out.species = j["species"].get<std::string>();
  }
  if (j.contains("bone_order")) {
    const std::vector<std::string> names = boneOrderNames();
    const nlohmann::json& order = j["bone_order"];
    if (!order.is_array() || order.size() != names.size())
      throw std::runtime_error(where + ": field 'bone_order' must be an array of " +
                               std::to_string(names.size()) + " bone names (\"" + names[0] +
                               "\", ...)");
    for (size_t i = 0; i < names.size(); ++i)
      if (order[i] != names[i])
        throw std::runtime_error(where + ": field 'bone_order[" + std::to_string(i) + "]' is " +
                                 order[i].dump() + "; expected \"" + names[i] +
                                 "\" (this build's bone order)");
  }
  const nlohmann::json* array = nullptr;
  std::string field = "bones";
  if (j.contains("bones")) {
    array = &j["bones"];
  } else if (j.contains("samples")) {
    field = "samples[0].bones";
    const nlohmann::json& samples = j["samples"];
    if (!samples.is_array() || samples.empty() || !samples[0].is_object() ||
        !samples[0].contains("bones"))
      throw std::runtime_error(where +
                               ": field 'samples' must be a non-empty array whose first "
                               "element has \"bones\" (as xmogen tpose writes)");
    array = &samples[0]["bones"];
  } else {
    throw std::runtime_error(where + ": no field 'bones' (an array of " +
                             std::to_string(kNumBones) + " lengths in metres)");
  }
  if (!array->is_array() || array->size() != static_cast<size_t>(kNumBones))
    throw std::runtime_error(
        where + ": field '" + field + "' must be an array of " + std::to_string(kNumBones) +
        " numbers (metres, bone parent(j) -> j for j = 1.." + std::to_string(kNumBones) +
        "), got " +
        (array->is_array() ? std::to_string(array->size()) + " elements" : array->type_name()));
  BoneLengths& bones = out.bones;
  for (int i = 0; i < kNumBones; ++i) {
    const nlohmann::json& v = (*array)[static_cast<size_t>(i)];
    if (!v.is_number())
      throw std::runtime_error(where + ": field '" + field + "': " + boneName("bones", i) + " is " +
                               v.dump() + "; expected a number (metres)");
    bones[i] = v.get<double>();
  }
  const std::string problem = skeletonBonesProblem(bones);
  if (!problem.empty()) throw std::runtime_error(where + ": field '" + field + "': " + problem);
  return out;
}

BoneLengths readBonesFile(const std::filesystem::path& path) {
  return readSkeletonFile(path).bones;
}

std::vector<std::string> boneOrderNames() {
  std::vector<std::string> names;
  for (int j = 1; j < kNumJoints; ++j)
    names.push_back(std::string(jointName(parentOf(j))) + "->" + jointName(j));
  return names;
}

void writeBonesFile(const std::filesystem::path& path, const std::string& species,
                    const BoneLengths& bones) {
  const std::string problem = skeletonBonesProblem(bones);
  if (!problem.empty()) throw std::runtime_error(path.string() + ": not written: " + problem);
  nlohmann::ordered_json j;
  j["format"] = "xmogen-bones";
  j["version"] = 1;
  j["species"] = species;
  j["units"] = "metres";
  j["bone_order"] = boneOrderNames();
  j["bones"] = std::vector<double>(bones.begin(), bones.end());
  writeFileAtomically(path, j.dump(1) + "\n");
}

}  // namespace xmogen
