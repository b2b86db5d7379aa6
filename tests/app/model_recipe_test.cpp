// `make model`'s recipe (scripts/train_default_model.sh, issue 6) run end to end with the `tiny`
// config on a small zoo: it writes a model bundle with every part and an evaluator, records each
// stage's command and the generator's two data-parallel ranks in the manifest, and a rerun skips
// every finished stage and leaves the bundle's weights as they were.
#include <filesystem>
#include <random>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "recipe_commands.h"
#include "run_command.h"
#include "test_paths.h"

namespace fs = std::filesystem;
using namespace xmogen;

TEST_CASE("model recipe: trains every stage (gen as two ranks), then a rerun skips them all",
          "[model][cli]") {
#if !XMOGEN_HAVE_TORCH
  WARN("SKIPPED: this build has no LibTorch, so nothing to train");
  return;
#endif
  const fs::path work = test::freshTempPath("model_recipe");
  // A port of its own, so that two test runs side by side do not meet on one.
  const int port = 30000 + int(std::random_device{}() % 20000);
  const auto first = test::runCommand(test::tinyModelRecipeCommand(work, port));
  INFO(first.output);
  REQUIRE(first.exit_code == 0);
  CHECK(first.output.find("gen: training as two ranks") != std::string::npos);

  const fs::path bundle = work / "default";
  for (const char* part : {"textenc", "cgae", "ae", "mcm", "gen", "length"})
    CHECK(fs::file_size(bundle / (std::string(part) + ".safetensors")) > 0);
  CHECK(fs::file_size(work / "evaluator" / "evaluator.safetensors") > 0);

  const nlohmann::json manifest = test::readJsonFile(bundle / "manifest.json");
  CHECK(manifest.at("config").at("name") == "tiny");
  const nlohmann::json& stages = manifest.at("stages");
  for (const char* stage : {"textenc", "cgae", "ae", "mcm", "gen"}) {
    INFO(stage);
    REQUIRE(stages.contains(stage));
    const std::string command = stages.at(stage).at("command_line");
    CHECK(command.find(std::string("xmogen train ") + stage) == 0);
    CHECK(command.find("--config tiny --seed 7 --threads 1") != std::string::npos);
  }
  CHECK(stages.at("gen").at("ranks") == 2);
  CHECK(stages.at("ae").value("ranks", 1) == 1);

  const std::string gen_sha = manifest.at("files").at("gen.safetensors").at("sha256");
  const auto second = test::runCommand(test::tinyModelRecipeCommand(work, port + 1));
  INFO(second.output);
  REQUIRE(second.exit_code == 0);
  for (const char* stage : {"textenc", "cgae", "ae", "mcm", "gen", "evaluator"})
    CHECK(second.output.find(std::string(stage) + ": already trained, skipped") !=
          std::string::npos);
  CHECK(
      test::readJsonFile(bundle / "manifest.json").at("files").at("gen.safetensors").at("sha256") ==
      gen_sha);
  fs::remove_all(work);
}
