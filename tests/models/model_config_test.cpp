#include "models/model_config.h"

#include <filesystem>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"

using namespace xmogen;

namespace {

std::string loadError(const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / "xmogen_config_test.json";
  writeFileAtomically(path, text);
  try {
    loadModelConfig(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("model configs: the three shipped sizes load, paper matches MARDM's widths", "[config]") {
  const ModelConfig tiny = builtinModelConfig("tiny");
  CHECK(tiny.name == "tiny");
  CHECK(tiny.train.window_frames % 4 == 0);
  const ModelConfig def = builtinModelConfig("default");
  CHECK(def.mtrans.width > tiny.mtrans.width);
  const ModelConfig paper = builtinModelConfig("paper");
  CHECK(paper.ae.width == 512);
  CHECK(paper.ae.latent == 512);
  CHECK(paper.mtrans.width == 1024);
  CHECK(paper.mtrans.heads == 16);
  CHECK(paper.mtrans.ffn == 4096);
  CHECK(paper.flow.blocks == 16);
  CHECK(paper.flow.width == 1792);
  CHECK_THROWS_WITH(builtinModelConfig("huge"),
                    Catch::Contains("unknown config 'huge'") && Catch::Contains("tiny"));
}

TEST_CASE("model configs: save as JSON and load back identically", "[config]") {
  const ModelConfig def = builtinModelConfig("default");
  const auto path = std::filesystem::temp_directory_path() / "xmogen_config_roundtrip.json";
  writeFileAtomically(path, modelConfigJson(def));
  CHECK(modelConfigJson(loadModelConfig(path)) == modelConfigJson(def));
}

TEST_CASE("model configs: bad files name the field and what was expected", "[config]") {
  CHECK_THAT(loadError("{\"name\": \"x\", \"ae\": {\"width\": -3}}"),
             Catch::Contains("ae.width: expected a positive integer"));
  CHECK_THAT(loadError("{\"name\": \"x\", \"ae\": {\"widht\": 3}}"),
             Catch::Contains("ae.widht: unknown field"));
  CHECK_THAT(loadError("{\"name\": \"x\", \"mtrans\": {\"width\": 100, \"heads\": 3}}"),
             Catch::Contains("must be divisible by heads"));
  CHECK_THAT(loadError("{\"name\": \"x\", \"ae\": {\"recon_weighting\": \"fancy\"}}"),
             Catch::Contains("expected one of group_balanced, uniform"));
  CHECK_THAT(loadError("{\"name\": \"x\", \"sample\": {\"solver\": \"rk4\"}}"),
             Catch::Contains("expected one of euler, heun"));
  CHECK_THAT(loadError("{\"name\": \"x\", \"sample\": {\"temperature\": -0.5}}"),
             Catch::Contains("sample.temperature: expected a finite number >= 0"));
  CHECK_THAT(loadError("{\"name\": \"x\", \"sample\": {\"guidance_schedule\": \"cubic\"}}"),
             Catch::Contains("sample.guidance_schedule: expected one of constant, linear"));
  CHECK_THAT(loadError("{\"name\": \"x\", \"train\": {\"ema_decay\": 1.5}}"),
             Catch::Contains("train.ema_decay"));
  CHECK_THAT(loadError("{\"name\": \"x\", \"train\": {\"window_frames\": 30}}"),
             Catch::Contains("multiple of 4"));
  CHECK_THAT(loadError("{\"name\": \"x\", \"decoder\": {}}"),
             Catch::Contains("decoder: unknown section"));
  CHECK_THAT(loadError("{\"ae\": {}}"), Catch::Contains("name"));
  CHECK_THAT(loadError("{\"name\": "), Catch::Contains("not valid JSON"));
}
