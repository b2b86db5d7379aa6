// `make ablations` (scripts/train_ablations.sh, issue 6) run end to end with the `tiny` config:
// from a bundle and evaluator made by the tiny model recipe, every ablation row's stages train
// as two data-parallel ranks, both tables are written with a row per part switched off, and a
// rerun skips every finished stage and leaves the weights as they were.
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "recipe_commands.h"
#include "run_command.h"
#include "test_paths.h"

namespace fs = std::filesystem;
using namespace xmogen;

namespace {

std::string ablationCommand(const fs::path& model_work, const fs::path& work, int port) {
  return "XMOGEN=" + test::xmogenExe() + " XMOGEN_ABLATION_WORK=" + work.string() +
         " XMOGEN_DATA=" + (model_work / "zoo20k").string() +
         " XMOGEN_ABLATION_FROM=" + (model_work / "default").string() +
         " XMOGEN_ABLATION_EVALUATOR=" + (model_work / "evaluator").string() +
         " XMOGEN_ABLATION_CONFIG=tiny XMOGEN_ABLATION_REPEATS=2 XMOGEN_ABLATION_TEXTS=8" +
         " GEN_STEPS=20 XMOGEN_ABLATION_PORT=" + std::to_string(port) + " " + XMOGEN_SOURCE_DIR +
         "/scripts/train_ablations.sh";
}

}  // namespace

TEST_CASE("ablation recipe: every row trains as two ranks, both tables have every part's row",
          "[model][cli]") {
#if !XMOGEN_HAVE_TORCH
  WARN("SKIPPED: this build has no LibTorch, so nothing to train");
  return;
#endif
  const fs::path root = test::freshTempPath("ablation_recipe");
  const fs::path model_work = root / "model";
  const fs::path work = root / "ablations";
  // Ports of its own, so that two test runs side by side do not meet on one.
  const int port = 30000 + int(std::random_device{}() % 20000);
  const auto model = test::runCommand(test::tinyModelRecipeCommand(model_work, port));
  INFO(model.output);
  REQUIRE(model.exit_code == 0);

  const auto first = test::runCommand(ablationCommand(model_work, work, port + 1));
  INFO(first.output);
  REQUIRE(first.exit_code == 0);
  CHECK(first.output.find("no_morph ae: training as two ranks") != std::string::npos);

  // Each row's retrained stages: two ranks, the generator at GEN_STEPS, the others copied.
  struct Row {
    const char* name;
    std::vector<const char*> trained;
  };
  const std::vector<Row> rows = {{"full", {"gen"}},
                                 {"no_cgae", {"gen"}},
                                 {"no_mcm", {"gen"}},
                                 {"no_words", {"gen"}},
                                 {"no_morph", {"ae", "mcm", "gen"}}};
  for (const Row& row : rows) {
    INFO(row.name);
    const nlohmann::json manifest = test::readJsonFile(work / row.name / "manifest.json");
    for (const char* stage : row.trained) {
      INFO(stage);
      const nlohmann::json& record = manifest.at("stages").at(stage);
      CHECK(record.at("ranks") == 2);
      CHECK(record.at("command_line").get<std::string>().find("--config tiny --seed 7") !=
            std::string::npos);
      if (std::string(stage) == "gen") CHECK(record.at("steps") == 20);
    }
  }

  for (const char* split : {"test", "test_unseen"}) {
    INFO(split);
    CHECK(fs::file_size(work / (std::string("ablations_") + split + ".md")) > 0);
    const nlohmann::json table =
        test::readJsonFile(work / (std::string("ablations_") + split + ".json"));
    int trained_rows = 0;
    for (const auto& row : table.at("rows")) {
      const std::string name = row.at("name");
      INFO(name);
      if (name == "Real") continue;
      if (name == "MARDM-like baseline") {
        CHECK(row.contains("note"));  // not part of the ablations: listed with its command
        continue;
      }
      CHECK_FALSE(row.contains("note"));
      CHECK(row.at("metrics").at("fid").at("n") == 2);
      CHECK(row.at("metrics").at("fid").at("mean").get<double>() > 0);
      ++trained_rows;
    }
    CHECK(trained_rows == 5);  // full, w/o CGAE prior, w/o morph loss, w/o MCM, w/o words
  }

  const auto sha = [&](const char* row) {
    return test::readJsonFile(work / row / "manifest.json")
        .at("files")
        .at("gen.safetensors")
        .at("sha256")
        .get<std::string>();
  };
  const std::string no_cgae_sha = sha("no_cgae");
  const auto second = test::runCommand(ablationCommand(model_work, work, port + 2));
  INFO(second.output);
  REQUIRE(second.exit_code == 0);
  for (const char* skipped : {"full gen", "no_cgae gen", "no_mcm gen", "no_words gen",
                              "no_morph ae", "no_morph mcm", "no_morph gen"})
    CHECK(second.output.find(std::string(skipped) + ": done already, skipped") !=
          std::string::npos);
  CHECK(sha("no_cgae") == no_cgae_sha);
  fs::remove_all(root);
}
