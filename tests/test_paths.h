// Where tests find the real data in ../shared and the built CLI. Tests that need ../shared call
// sharedPathOrSkip(), which skips with a message naming the missing path instead of failing.
#pragma once

#include <filesystem>
#include <string>

#include <unistd.h>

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

// temp/xmogen_<name>_<pid>, removed if it exists and not created: tests that check "nothing was
// written" need it absent.
inline std::filesystem::path freshTempPath(const std::string& name) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() /
                                  ("xmogen_" + name + "_" + std::to_string(long(::getpid())));
  std::filesystem::remove_all(p);
  return p;
}

// A model bundle's temp path, freshTempPath(name), with its run folder PATH.runs removed too.
inline std::filesystem::path freshBundlePath(const std::string& name) {
  const std::filesystem::path p = freshTempPath(name);
  std::filesystem::remove_all(p.string() + ".runs");
  return p;
}

// Removes a bundle and its run folder.
inline void removeBundle(const std::filesystem::path& bundle) {
  std::filesystem::remove_all(bundle);
  std::filesystem::remove_all(bundle.string() + ".runs");
}

}  // namespace xmogen::test
