#include "models/config_variants.h"

#include <stdexcept>

#include "core/atomic_file.h"
#include "core/species_table.h"

namespace xmogen {

namespace {

using nlohmann::json;

std::string typeName(const json& field) {
  if (field.is_boolean()) return "true or false";
  if (field.is_string()) return "a string";
  if (field.is_number_integer()) return "an integer";
  return "a number";
}

bool sameType(const json& field, const json& value) {
  if (field.is_boolean()) return value.is_boolean();
  if (field.is_string()) return value.is_string();
  if (field.is_number_integer()) return value.is_number_integer();
  return value.is_number();  // a real field takes 0 as well as 0.0
}

const json& variantsFile() {
  static const json variants = [] {
    const auto path = resourceDir() / "configs" / "variants.json";
    json doc;
    try {
      doc = json::parse(readFile(path));
    } catch (const json::parse_error& e) {
      throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
    }
    if (!doc.is_object())
      throw std::runtime_error(path.string() + ": expected an object of named variants");
    for (const auto& [name, overrides] : doc.items()) {
      if (name.empty() || name.find('+') != std::string::npos)
        throw std::runtime_error(path.string() + ": '" + name +
                                 "': a variant name must be non-empty and without '+'");
      // Checked once against the built-in defaults, so a typo fails whichever variant is asked.
      applyConfigOverrides(ModelConfig{}, overrides, path.string() + ": " + name);
    }
    return doc;
  }();
  return variants;
}

}  // namespace

ModelConfig applyConfigOverrides(ModelConfig config, const json& overrides,
                                 const std::string& where) {
  if (!overrides.is_object())
    throw std::runtime_error(where + ": expected an object of \"section.field\": value overrides");
  json doc = json::parse(modelConfigJson(config));
  for (const auto& [key, value] : overrides.items()) {
    const size_t dot = key.find('.');
    const std::string section = key.substr(0, dot);
    const std::string field = dot == std::string::npos ? "" : key.substr(dot + 1);
    if (dot == std::string::npos || section == "name" || !doc.contains(section) ||
        !doc[section].is_object() || !doc[section].contains(field))
      throw std::runtime_error(where + ": " + key +
                               ": unknown field (expected \"section.field\" of a config field, "
                               "such as \"mtrans.use_words\")");
    json& slot = doc[section][field];
    if (!sameType(slot, value))
      throw std::runtime_error(where + ": " + key + ": expected " + typeName(slot) + ", got " +
                               value.dump());
    slot = value;
  }
  // The config's own rules (ranges, allowed names) on the result, naming `where`.
  return parseModelConfig(doc.dump(), where);
}

std::vector<std::string> configVariantNames() {
  std::vector<std::string> names;
  for (const auto& [name, overrides] : variantsFile().items()) names.push_back(name);
  return names;  // nlohmann::json objects iterate in key order
}

json configVariantOverrides(const std::string& variant) {
  const json& all = variantsFile();
  if (!all.contains(variant)) {
    std::string have;
    for (const std::string& n : configVariantNames()) have += " " + n;
    throw std::runtime_error("unknown variant '" + variant + "' (have:" + have + ")");
  }
  return all.at(variant);
}

ModelConfig variantConfig(const ModelConfig& base, const std::string& variant) {
  ModelConfig c = applyConfigOverrides(base, configVariantOverrides(variant),
                                       "variant '" + variant + "' of config '" + base.name + "'");
  c.name = base.name + "+" + variant;
  return c;
}

std::string variantOfConfigName(const std::string& config_name) {
  const auto plus = config_name.rfind('+');
  return plus == std::string::npos ? "" : config_name.substr(plus + 1);
}

std::vector<std::string> differingConfigFields(const ModelConfig& a, const ModelConfig& b) {
  const json ja = json::parse(modelConfigJson(a)), jb = json::parse(modelConfigJson(b));
  std::vector<std::string> out;
  for (const auto& [section, fields] : ja.items()) {
    if (!fields.is_object()) continue;  // name
    for (const auto& [field, value] : fields.items())
      if (value != jb.at(section).at(field)) out.push_back(section + "." + field);
  }
  return out;
}

}  // namespace xmogen
