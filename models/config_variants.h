// Named variants of a model config (issue 5's ablation and compressor tables): the same pipeline
// trained with one part switched off, described as data in resources/configs/variants.json,
//
//   {"no_words": {"mtrans.use_words": false}, "mardm_like": {"mtrans.text_mode": "adaln", ...}}
//
// each a set of dotted overrides "section.field" of the config (models/model_config.h). A
// variant's config is named "BASE+VARIANT" ("default+no_words"), so a variant bundle is never
// mistaken for the base one (stage training refuses a bundle of another config name).
//
// Validity rules (std::runtime_error naming `where` and the key):
//  1. overrides is a JSON object; every key is "section.field" of an existing field (not name);
//  2. a value has the field's type: true/false for flags, a string for names, an integer for
//     counts, a number for real values;
//  3. the resulting config passes parseModelConfig's rules (ranges, allowed names).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "models/model_config.h"

namespace xmogen {

// `config` with `overrides` applied; its name is kept.
ModelConfig applyConfigOverrides(ModelConfig config, const nlohmann::json& overrides,
                                 const std::string& where);

// The variants of resources/configs/variants.json, sorted by name.
std::vector<std::string> configVariantNames();
// The overrides of one variant; an unknown name lists the known ones.
nlohmann::json configVariantOverrides(const std::string& variant);
// `base` with the variant's overrides, named "BASE+VARIANT".
ModelConfig variantConfig(const ModelConfig& base, const std::string& variant);
// The VARIANT of a config named "BASE+VARIANT" (variant names have no '+'); "" for a base config.
std::string variantOfConfigName(const std::string& config_name);

// "section.field" of every field (name excluded) whose value differs between a and b, sorted.
std::vector<std::string> differingConfigFields(const ModelConfig& a, const ModelConfig& b);

}  // namespace xmogen
