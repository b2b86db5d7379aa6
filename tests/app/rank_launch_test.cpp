// scripts/lib/ranks.sh, the rank launcher both training scripts source: each of N ranks gets its
// own RANK, the world size and the port, writes its own log (appended, so a resumed stage keeps
// the earlier record), and the launch fails when any rank fails, after waiting for all of them.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "run_command.h"
#include "test_paths.h"

namespace fs = std::filesystem;
using namespace xmogen;

namespace {

std::string readText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Sources the launcher in a clean bash (no RANK or WORLD_SIZE inherited) and runs SCRIPT.
test::CommandResult launch(const std::string& script) {
  return test::runCommand("env -u RANK -u WORLD_SIZE -u MASTER_PORT bash -c 'source " +
                          std::string(XMOGEN_SOURCE_DIR) + "/scripts/lib/ranks.sh && " + script +
                          "'");
}

// A rank's line: what the launcher gave it, or "unset".
const std::string kReport =
    R"(sh -c "echo rank=\${RANK:-unset} of \${WORLD_SIZE:-unset} port \${MASTER_PORT:-unset}")";

}  // namespace

TEST_CASE("rank launcher: two ranks get their rank, world size and port, each in its own log",
          "[cli][ranks]") {
  const fs::path dir = test::freshTempPath("rank_launch_two");
  fs::create_directories(dir);
  const std::string base = (dir / "gen").string();
  const auto run = launch("run_ranks 2 29999 " + base + " " + kReport);
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  CHECK(readText(base + ".log") == "rank=0 of 2 port 29999\n");
  CHECK(readText(base + ".rank1.log") == "rank=1 of 2 port 29999\n");
  CHECK(launch("rank_logs 2 " + base).output == base + ".log\n" + base + ".rank1.log\n");

  // A second launch (a resumed stage) appends to the logs instead of replacing them.
  REQUIRE(launch("run_ranks 2 29999 " + base + " " + kReport).exit_code == 0);
  CHECK(readText(base + ".log") == "rank=0 of 2 port 29999\nrank=0 of 2 port 29999\n");
}

TEST_CASE("rank launcher: one rank runs as a plain process, without the rank variables",
          "[cli][ranks]") {
  const fs::path dir = test::freshTempPath("rank_launch_one");
  fs::create_directories(dir);
  const std::string base = (dir / "evaluator").string();
  const auto run = launch("run_ranks 1 \"\" " + base + " " + kReport);
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  CHECK(readText(base + ".log") == "rank=unset of unset port unset\n");
  CHECK_FALSE(fs::exists(base + ".rank1.log"));
}

TEST_CASE("rank launcher: a failing rank fails the launch, after the other rank has finished",
          "[cli][ranks]") {
  const fs::path dir = test::freshTempPath("rank_launch_fail");
  fs::create_directories(dir);
  const std::string base = (dir / "gen").string();
  // Rank 1 fails at once; rank 0 is still working when it does, and must be waited for.
  const auto run = launch("run_ranks 2 29999 " + base +
                          R"( sh -c "if [ \$RANK = 1 ]; then echo rank 1 broke; exit 3; fi;)" +
                          R"( sleep 1; echo rank 0 finished")");
  INFO(run.output);
  CHECK(run.exit_code != 0);
  CHECK(readText(base + ".log") == "rank 0 finished\n");
  // The tail of every rank's log goes to stderr, so the caller's message can point at it.
  CHECK(run.output.find("rank 1 broke") != std::string::npos);
  CHECK(run.output.find("rank 0 finished") != std::string::npos);
}
