#include "core/git_commit.h"

#include <cstdio>
#include <cstdlib>

namespace xmogen {

std::string gitCommit() {
  if (const char* env = std::getenv("XMOGEN_GIT_COMMIT")) return env;
  std::string out;
  if (FILE* p = ::popen("git rev-parse HEAD 2>/dev/null", "r")) {
    char buf[128];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    if (::pclose(p) != 0) out.clear();
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

}  // namespace xmogen
