// The shell commands of the recipe tests (tests/app/*_recipe_test.cpp): `make model`'s script run
// with the `tiny` config on a small zoo, and the JSON files those scripts write.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "test_paths.h"

namespace xmogen::test {

inline nlohmann::json readJsonFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  return nlohmann::json::parse(in);
}

// scripts/train_default_model.sh into WORK with `tiny` and 240 clips, not installed; its two
// generator ranks meet on PORT.
inline std::string tinyModelRecipeCommand(const std::filesystem::path& work, int port) {
  return "XMOGEN=" + xmogenExe() + " XMOGEN_MODEL_WORK=" + work.string() +
         " XMOGEN_MODEL_CONFIG=tiny XMOGEN_MODEL_CLIPS=240 XMOGEN_NO_INSTALL=1" +
         " XMOGEN_MODEL_PORT=" + std::to_string(port) + " " + XMOGEN_SOURCE_DIR +
         "/scripts/train_default_model.sh";
}

}  // namespace xmogen::test
