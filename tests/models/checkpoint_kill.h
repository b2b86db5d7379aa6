// Killing a real training process right after it checkpoints, for the exact --resume tests
// (trainer, stage pipeline, evaluator).
#pragma once

#include <signal.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <string>

#include "core/safetensors.h"
#include "tests/models/child_process.h"

namespace xmogen::test {

// The step a checkpoint file records; -1 when it is absent or being replaced while read.
inline int checkpointStep(const std::filesystem::path& path) {
  try {
    return std::stoi(SafetensorsFile::read(path).metadata().at("step"));
  } catch (const std::exception&) {
    return -1;
  }
}

// Runs `command` in the background and SIGKILLs it right after its checkpoint reaches
// `min_step`, while it trains on. Returns the step of the checkpoint it left.
inline int runUntilCheckpointThenKill(const std::string& command,
                                      const std::filesystem::path& checkpoint, int min_step) {
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    ::execl("/bin/sh", "sh", "-c", ("exec " + command + " >/dev/null 2>&1").c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const bool saw_checkpoint =
      waitFor([&] { return checkpointStep(checkpoint) >= min_step; }, std::chrono::seconds(300));
  ::kill(child, SIGKILL);
  CHECK(waitChild(child) == 128 + SIGKILL);
  REQUIRE(saw_checkpoint);
  return checkpointStep(checkpoint);
}

}  // namespace xmogen::test
