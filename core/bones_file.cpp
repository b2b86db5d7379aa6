#include "core/bones_file.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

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

BoneLengths readBonesFile(const std::filesystem::path& path) {
  const std::string where = path.string();
  std::ifstream in(path);
  if (!in) throw std::runtime_error(where + ": cannot open the bones file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(where + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object())
    throw std::runtime_error(where +
                             ": expected a JSON object with \"bones\" (or the output of "
                             "xmogen tpose --out FILE.json)");
  if (j.contains("units") && j["units"] != "metres")
    throw std::runtime_error(where + ": field 'units' is " + j["units"].dump() +
                             "; expected \"metres\"");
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
  BoneLengths bones{};
  for (int i = 0; i < kNumBones; ++i) {
    const nlohmann::json& v = (*array)[static_cast<size_t>(i)];
    if (!v.is_number())
      throw std::runtime_error(where + ": field '" + field + "': " + boneName("bones", i) + " is " +
                               v.dump() + "; expected a number (metres)");
    bones[i] = v.get<double>();
  }
  const std::string problem = skeletonBonesProblem(bones);
  if (!problem.empty()) throw std::runtime_error(where + ": field '" + field + "': " + problem);
  return bones;
}

}  // namespace xmogen
