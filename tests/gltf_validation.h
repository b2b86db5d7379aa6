// The Khronos glTF validator (tests/tools/validate_gltf.mjs, npm's gltf-validator) as the tests
// that write .glb files call it: the glTF export's tests and the demo's.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "run_command.h"

namespace xmogen::test {

// Validates `file`: CHECKs no errors and no warnings (an armature-only file has one info: the skin
// that no mesh uses) and returns true; returns false (and WARNs) when node or the validator is absent.
inline bool validateWithKhronos(const std::filesystem::path& file) {
  const std::filesystem::path script =
      std::filesystem::path(XMOGEN_TEST_TOOLS_DIR) / "validate_gltf.mjs";
  if (runCommand("node --version").exit_code != 0) {
    WARN("SKIPPED Khronos validation: node is not installed (scripts/install-deps.sh installs it)");
    return false;
  }
  const auto r = runCommand("node " + script.string() + " " + file.string());
  if (r.exit_code == 2) {
    WARN("SKIPPED Khronos validation: " << r.output);
    return false;
  }
  INFO(r.output);
  CHECK(r.exit_code == 0);
  const auto summary = r.output.rfind("validate_gltf:");
  std::printf("%s: %s\n", file.filename().string().c_str(),
              summary == std::string::npos ? "" : r.output.substr(summary).c_str());
  CHECK(r.output.find("\"numErrors\": 0") != std::string::npos);
  CHECK(r.output.find("\"numWarnings\": 0") != std::string::npos);
  return true;
}

}  // namespace xmogen::test
