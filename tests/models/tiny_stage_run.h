// One stage of the tiny config on the 150-clip test zoo (tests/models/ae_test_zoo.h), for the
// tests that call trainStage in this process: one thread, seed 3.
#pragma once

#include <filesystem>
#include <string>

#include "models/stage_training.h"
#include "tests/models/ae_test_zoo.h"

namespace xmogen::test {

inline StageRunOptions tinyStageRun(const std::string& stage, const std::filesystem::path& out,
                                    int steps) {
  StageRunOptions o;
  o.stage = stage;
  o.data = aeTestZoo().dir();
  o.config = "tiny";
  o.bundle = out;
  o.steps = steps;
  o.threads = 1;
  o.seed = 3;
  o.command_line = "test " + stage;
  return o;
}

}  // namespace xmogen::test
