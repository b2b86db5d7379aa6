// Where tests find the real data in ../shared and the built CLI. Tests that need ../shared call
// sharedPathOrSkip(), which skips with a message naming the missing path instead of failing.
#pragma once

#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

namespace xmogen::test {

inline std::filesystem::path sharedDir() { return XMOGEN_SHARED_DIR; }

// Returns ../shared/<relative>; WARNs and returns an empty path when it is absent.
inline std::filesystem::path sharedPath(const std::string& relative) {
  const std::filesystem::path p = sharedDir() / relative;
  if (!std::filesystem::exists(p)) {
    WARN("SKIPPED: " << p.string()
                     << " is absent (real data lives in ../shared, outside the repo)");
    return {};
  }
  return p;
}

inline std::string xmogenExe() { return XMOGEN_XMOGEN_EXE; }

}  // namespace xmogen::test
