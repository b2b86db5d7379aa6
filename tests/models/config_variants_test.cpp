// Named config variants (models/config_variants.h): the shipped variants.json, dotted overrides
// and their refusals.
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "models/config_variants.h"
#include "models/model_config.h"

using namespace xmogen;
using nlohmann::json;

namespace {

std::string overrideError(const json& overrides) {
  try {
    applyConfigOverrides(builtinModelConfig("tiny"), overrides, "test.json: v");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("config variants: every shipped variant changes exactly the fields it lists",
          "[config][variants]") {
  const std::vector<std::string> names = configVariantNames();
  for (const char* expected : {"no_words", "no_cgae", "no_morph", "no_mcm", "mardm_like", "ae_vq",
                               "ae_fsq", "ae_rvq", "ae8k", "ae32k", "plain_ae"})
    CHECK(std::count(names.begin(), names.end(), expected) == 1);
  const ModelConfig tiny = builtinModelConfig("tiny");
  // Against default, the config the variants are trained from (mardm_like switches off its foot
  // term, which tiny does not have).
  const ModelConfig base = builtinModelConfig("default");
  for (const std::string& name : names) {
    INFO(name);
    const ModelConfig v = variantConfig(base, name);
    CHECK(v.name == "default+" + name);
    CHECK(variantOfConfigName(v.name) == name);
    std::vector<std::string> keys;
    const json overrides = configVariantOverrides(name);  // items() must not outlive it
    for (const auto& [key, value] : overrides.items()) keys.push_back(key);
    std::sort(keys.begin(), keys.end());
    CHECK(differingConfigFields(base, v) == keys);
  }
  const ModelConfig mardm = variantConfig(builtinModelConfig("default"), "mardm_like");
  CHECK(mardm.name == "default+mardm_like");
  CHECK(variantOfConfigName("default").empty());
  CHECK(mardm.mtrans.text_mode == "adaln");
  CHECK_FALSE(mardm.mtrans.use_tpose);
  CHECK(mardm.ae.morph_weight == 0);
  CHECK(mardm.ae.foot_weight == 0);
  CHECK(builtinModelConfig("default").ae.foot_weight > 0);
  CHECK(mardm.flow.guide_weight == 0);
  CHECK(mardm.mtrans.width == builtinModelConfig("default").mtrans.width);
  CHECK_FALSE(variantConfig(tiny, "no_words").mtrans.use_words);
  CHECK(variantConfig(tiny, "ae_rvq").ae.bottleneck == "rvq");
  // A variant's config survives the manifest round trip with its name and text mode.
  const ModelConfig back = parseModelConfig(modelConfigJson(mardm), "manifest");
  CHECK(modelConfigJson(back) == modelConfigJson(mardm));
}

TEST_CASE("config variants: unknown keys, wrong types and bad values are refused by name",
          "[config][variants]") {
  CHECK_THAT(overrideError({{"mtrans.use_wrods", false}}),
             Catch::Contains("test.json: v: mtrans.use_wrods: unknown field"));
  CHECK_THAT(overrideError({{"use_words", false}}), Catch::Contains("use_words: unknown field"));
  CHECK_THAT(overrideError({{"decoder.width", 3}}),
             Catch::Contains("decoder.width: unknown field"));
  CHECK_THAT(overrideError({{"name", "x"}}), Catch::Contains("name: unknown field"));
  CHECK_THAT(overrideError({{"mtrans.use_words", 0}}),
             Catch::Contains("mtrans.use_words: expected true or false, got 0"));
  CHECK_THAT(overrideError({{"ae.width", 2.5}}), Catch::Contains("ae.width: expected an integer"));
  CHECK_THAT(overrideError({{"ae.bottleneck", 3}}),
             Catch::Contains("ae.bottleneck: expected a string"));
  CHECK_THAT(overrideError({{"flow.guide_weight", "none"}}),
             Catch::Contains("flow.guide_weight: expected a number"));
  CHECK_THAT(overrideError({{"ae.width", -4}}),
             Catch::Contains("test.json: v: ae.width: expected a positive integer"));
  CHECK_THAT(overrideError({{"mtrans.text_mode", "film"}}),
             Catch::Contains("mtrans.text_mode: expected one of adaln, cross"));
  CHECK_THAT(overrideError(json::array({1})), Catch::Contains("test.json: v: expected an object"));
  // An integer is a valid real value (variants.json writes "ae.morph_weight": 0).
  CHECK(applyConfigOverrides(builtinModelConfig("tiny"), {{"ae.morph_weight", 0}}, "t")
            .ae.morph_weight == 0.0);
  CHECK_THROWS_WITH(variantConfig(builtinModelConfig("tiny"), "no_wings"),
                    Catch::Contains("unknown variant 'no_wings'") && Catch::Contains("no_words") &&
                        Catch::Contains("mardm_like"));
  // variants.json is not a model config.
  CHECK_THROWS_WITH(builtinModelConfig("variants"),
                    Catch::Contains("unknown config 'variants'") && !Catch::Contains(" variants"));
}

TEST_CASE("config variants: a config file's text_mode is validated, naming file and field",
          "[config][variants]") {
  CHECK_THROWS_WITH(
      parseModelConfig("{\"name\": \"x\", \"mtrans\": {\"text_mode\": \"film\"}}", "x.json"),
      Catch::Contains("x.json: mtrans.text_mode: expected one of adaln, cross"));
  CHECK(parseModelConfig("{\"name\": \"x\", \"mtrans\": {\"text_mode\": \"adaln\"}}", "x.json")
            .mtrans.text_mode == "adaln");
  // A manifest written before the field existed reads as the method's cross-attention.
  CHECK(parseModelConfig("{\"name\": \"x\"}", "x.json").mtrans.text_mode == "cross");
}
