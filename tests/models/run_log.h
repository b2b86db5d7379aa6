// A training run's JSONL log (BUNDLE.runs/STAGE/log.jsonl, trainer.h) as the tests read it: one
// JSON object per logged step, blank lines skipped.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace xmogen::test {

inline std::vector<nlohmann::json> readRunLog(const std::filesystem::path& path) {
  std::vector<nlohmann::json> lines;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

}  // namespace xmogen::test
