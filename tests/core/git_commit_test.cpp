// gitCommit: the manifest's provenance comes from XMOGEN_GIT_COMMIT when set, else from git.
#include "core/git_commit.h"

#include <cstdlib>
#include <regex>
#include <string>

#include <catch2/catch.hpp>

TEST_CASE("gitCommit: XMOGEN_GIT_COMMIT wins, else git's HEAD as 40 hex digits or nothing",
          "[git_commit]") {
  const char* before = std::getenv("XMOGEN_GIT_COMMIT");
  const std::string saved = before ? before : "";
  ::setenv("XMOGEN_GIT_COMMIT", "6c7cd95", 1);
  CHECK(xmogen::gitCommit() == "6c7cd95");
  ::unsetenv("XMOGEN_GIT_COMMIT");
  // Built from a clone, the tests run inside its work tree; from a tarball git finds nothing.
  const std::string head = xmogen::gitCommit();
  CHECK((head.empty() || std::regex_match(head, std::regex("[0-9a-f]{40}"))));
  if (before) ::setenv("XMOGEN_GIT_COMMIT", saved.c_str(), 1);
}
