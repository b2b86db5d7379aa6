#include "core/species_table.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/bones_file.h"
#include "core/text_match.h"

namespace xmogen {

namespace {

using nlohmann::json;

constexpr int kFormatVersion = 1;
const std::set<std::string> kKnownGaits{"walk",   "amble", "pace", "trot", "canter",
                                        "gallop", "bound", "hop",  "run",  "skip"};

// Typed field access that names the file, the entry and the field in every error.
class EntryReader {
 public:
  EntryReader(const json& j, std::string where) : j_(j), where_(std::move(where)) {}

  const json& field(const char* name) const {
    if (!j_.is_object() || !j_.contains(name))
      throw std::runtime_error(where_ + ": missing field '" + name + "'");
    return j_.at(name);
  }
  std::string string(const char* name) const {
    const json& v = field(name);
    if (!v.is_string())
      throw std::runtime_error(where_ + ": field '" + name + "' must be a string");
    return v.get<std::string>();
  }
  double number(const char* name) const {
    const json& v = field(name);
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      throw std::runtime_error(where_ + ": field '" + name + "' must be a finite number");
    return v.get<double>();
  }
  bool boolean(const char* name) const {
    const json& v = field(name);
    if (!v.is_boolean())
      throw std::runtime_error(where_ + ": field '" + name + "' must be true or false");
    return v.get<bool>();
  }
  const std::string& where() const { return where_; }

 private:
  const json& j_;
  std::string where_;
};

bool validId(const std::string& id) {
  if (id.empty()) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

Species parseSpecies(const json& j, const std::string& where_prefix) {
  Species s;
  const EntryReader top(j, where_prefix);
  s.id = top.string("id");
  const EntryReader r(j, where_prefix + " ('" + s.id + "')");
  if (!validId(s.id))
    throw std::runtime_error(r.where() + ": field 'id' must be lower-case [a-z0-9_], non-empty");
  s.display_name = r.string("display_name");
  s.scientific_name = r.string("scientific_name");
  s.wordnet_lemma = r.string("wordnet_lemma");
  s.family = r.string("family");
  const std::string plan = r.string("body_plan");
  if (!parseBodyPlan(plan, &s.plan))
    throw std::runtime_error(r.where() + ": field 'body_plan' is '" + plan +
                             "', expected biped or quadruped");
  s.has_tail = r.boolean("has_tail");
  const json& bones = r.field("bones_m");
  if (!bones.is_array() || bones.size() != kNumBones)
    throw std::runtime_error(r.where() + ": field 'bones_m' must be an array of " +
                             std::to_string(kNumBones) + " lengths in metres");
  for (int i = 0; i < kNumBones; ++i) {
    if (!bones[i].is_number())
      throw std::runtime_error(r.where() + ": bones_m[" + std::to_string(i) + "] (" +
                               jointName(i + 1) + ") must be a length in metres");
    s.bones[i] = bones[i].get<double>();
  }
  // The rules every skeleton keeps (core/bones_file.h), then the tail agreeing with has_tail.
  const std::string problem = skeletonBonesProblem(s.bones, "bones_m");
  if (!problem.empty()) throw std::runtime_error(r.where() + ": " + problem);
  if ((s.bones[kTail1 - 1] > 0) != s.has_tail)
    throw std::runtime_error(
        r.where() + ": bones_m[" + std::to_string(kTail1 - 1) + "] (" + jointName(kTail1) +
        ") must be " +
        (s.has_tail ? "> 0 because has_tail is true" : "0 because has_tail is false"));
  s.shoulder_height_m = r.number("shoulder_height_m");
  s.hip_height_m = r.number("hip_height_m");
  s.mass_kg = r.number("mass_kg");
  const EntryReader g(r.field("gait"), r.where() + " gait");
  s.gait.walk_speed_mps = g.number("walk_mps");
  s.gait.trot_speed_mps = g.number("trot_mps");
  s.gait.top_speed_mps = g.number("top_mps");
  if (!(s.gait.walk_speed_mps > 0 && s.gait.walk_speed_mps <= s.gait.trot_speed_mps &&
        s.gait.trot_speed_mps <= s.gait.top_speed_mps))
    throw std::runtime_error(g.where() + ": expected 0 < walk_mps <= trot_mps <= top_mps");
  const json& gaits = g.field("gaits");
  if (!gaits.is_array() || gaits.empty())
    throw std::runtime_error(g.where() + ": field 'gaits' must be a non-empty array");
  for (const json& name : gaits) {
    if (!name.is_string() || !kKnownGaits.count(name.get<std::string>()))
      throw std::runtime_error(g.where() + ": unknown gait " + name.dump() +
                               " (known: walk amble pace trot canter gallop bound hop run skip)");
    s.gait.gaits.push_back(name.get<std::string>());
  }
  s.gait.can_jump = g.boolean("can_jump");
  if (j.contains("source") && j["source"].is_string()) s.source = j["source"].get<std::string>();
  return s;
}

json toJson(const Species& s) {
  json bones = json::array();
  for (double b : s.bones) bones.push_back(std::round(b * 1e6) / 1e6);  // micrometre precision
  return json{{"id", s.id},
              {"display_name", s.display_name},
              {"scientific_name", s.scientific_name},
              {"wordnet_lemma", s.wordnet_lemma},
              {"family", s.family},
              {"body_plan", std::string(bodyPlanName(s.plan))},
              {"has_tail", s.has_tail},
              {"bones_m", bones},
              {"shoulder_height_m", s.shoulder_height_m},
              {"hip_height_m", s.hip_height_m},
              {"mass_kg", s.mass_kg},
              {"gait",
               {{"walk_mps", s.gait.walk_speed_mps},
                {"trot_mps", s.gait.trot_speed_mps},
                {"top_mps", s.gait.top_speed_mps},
                {"gaits", s.gait.gaits},
                {"can_jump", s.gait.can_jump}}},
              {"source", s.source}};
}

}  // namespace

SpeciesTable::SpeciesTable(std::vector<Species> rows) : rows_(std::move(rows)) {}

SpeciesTable SpeciesTable::load(const std::filesystem::path& path) {
  return parse(readFile(path), path.string());
}

SpeciesTable SpeciesTable::parse(const std::string& text, const std::string& where) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(where + ": not valid JSON: " + e.what());
  }
  const EntryReader top(doc, where);
  if (top.string("format") != "xmogen-species")
    throw std::runtime_error(where + ": field 'format' must be \"xmogen-species\"");
  const double version = top.number("version");
  if (version != kFormatVersion)
    throw std::runtime_error(where + ": format version " + std::to_string(int(version)) +
                             " is not supported (this build reads version " +
                             std::to_string(kFormatVersion) + ")");
  const json& list = top.field("species");
  if (!list.is_array() || list.empty())
    throw std::runtime_error(where + ": field 'species' must be a non-empty array");
  std::vector<Species> rows;
  std::set<std::string> ids;
  for (size_t i = 0; i < list.size(); ++i) {
    Species s = parseSpecies(list[i], where + ": species[" + std::to_string(i) + "]");
    if (!ids.insert(s.id).second)
      throw std::runtime_error(where + ": species[" + std::to_string(i) + "]: id '" + s.id +
                               "' appears twice");
    rows.push_back(std::move(s));
  }
  return SpeciesTable(std::move(rows));
}

void SpeciesTable::save(const std::filesystem::path& path) const {
  const json bone_names = boneOrderNames();
  json list = json::array();
  for (const Species& s : rows_) list.push_back(toJson(s));
  const json doc{{"format", "xmogen-species"},
                 {"version", kFormatVersion},
                 {"units", "metres, m/s, kg"},
                 {"bone_order", bone_names},
                 {"species", list}};
  const std::string text = doc.dump(1) + "\n";
  // Every later command loads this file: one it would refuse is not written over a good one.
  parse(text, path.string() + " (not written)");
  writeFileAtomically(path, text);
}

void validateSpecies(const Species& s, const std::string& where) { parseSpecies(toJson(s), where); }

const Species* SpeciesTable::find(std::string_view id) const {
  for (const Species& s : rows_)
    if (s.id == id) return &s;
  return nullptr;
}

const Species& SpeciesTable::at(std::string_view id) const {
  if (const Species* s = find(id)) return *s;
  std::vector<std::string> names;
  for (const Species& s : rows_) names.push_back(s.id);
  const auto near = nearestStrings(std::string(id), names, 3);
  std::string msg = "unknown species '" + std::string(id) + "'";
  if (!near.empty()) {
    msg += "; did you mean:";
    for (const auto& n : near) msg += " " + n;
  }
  throw std::runtime_error(msg + " (xmogen data stats or resources/species.json list them)");
}

std::filesystem::path resourceDir() {
  if (const char* env = std::getenv("XMOGEN_RESOURCE_DIR"); env && *env) return env;
  return XMOGEN_RESOURCE_DIR;
}

const SpeciesTable& builtinSpecies() {
  static std::once_flag once;
  static SpeciesTable table;
  std::call_once(once, [] { table = SpeciesTable::load(resourceDir() / "species.json"); });
  return table;
}

}  // namespace xmogen
