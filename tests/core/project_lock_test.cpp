// One studio per project file (core/project_lock.h): a second holder is refused naming the
// first, the lock ends with the process that held it (a kill -9 leaves none behind), and a
// folder where no lock can be made does not refuse anything.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "core/project_lock.h"
#include "test_paths.h"

namespace fs = std::filesystem;
using namespace xmogen;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p = test::freshTempPath("lock_test_" + name);
  fs::create_directories(p);
  return p;
}

}  // namespace

TEST_CASE("project lock: a second holder is refused naming the first, then gets it", "[lock]") {
  const fs::path dir = scratch("twice");
  const fs::path project = dir / "p.json";
  std::string holder;
  {
    std::optional<ProjectLock> first = ProjectLock::acquire(project);
    REQUIRE(first);
    CHECK(first->held());
    CHECK(fs::exists(lockPathFor(project)));
    // A second studio in the same process opens the file anew: flock refuses it as well.
    CHECK_FALSE(ProjectLock::acquire(project, &holder));
    CHECK(holder == "pid " + std::to_string(::getpid()));
  }
  CHECK_FALSE(fs::exists(lockPathFor(project)));  // removed when let go
  std::optional<ProjectLock> again = ProjectLock::acquire(project);
  REQUIRE(again);
  CHECK(again->held());
  fs::remove_all(dir);
}

TEST_CASE("project lock: a holder killed with SIGKILL leaves no lock behind", "[lock]") {
  const fs::path dir = scratch("killed");
  const fs::path project = dir / "p.json";
  int ready[2];
  REQUIRE(::pipe(ready) == 0);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    std::optional<ProjectLock> lock = ProjectLock::acquire(project);
    const char ok = lock && lock->held() ? '1' : '0';
    (void)::write(ready[1], &ok, 1);
    for (;;) ::pause();  // holds it until killed
  }
  char ok = 0;
  REQUIRE(::read(ready[0], &ok, 1) == 1);
  REQUIRE(ok == '1');
  std::string holder;
  CHECK_FALSE(ProjectLock::acquire(project, &holder));
  CHECK(holder == "pid " + std::to_string(child));
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  // The lock file is still there (nobody removed it), but nobody holds it.
  CHECK(fs::exists(lockPathFor(project)));
  std::optional<ProjectLock> after = ProjectLock::acquire(project);
  REQUIRE(after);
  CHECK(after->held());
  ::close(ready[0]);
  ::close(ready[1]);
  fs::remove_all(dir);
}

TEST_CASE("project lock: where no lock file can be made, nothing is refused", "[lock]") {
  const fs::path missing = fs::temp_directory_path() / "xmogen_lock_test_no_such_folder" / "p.json";
  fs::remove_all(missing.parent_path());
  std::optional<ProjectLock> lock = ProjectLock::acquire(missing);
  REQUIRE(lock);
  CHECK_FALSE(lock->held());
  CHECK(ProjectLock::acquire(missing));  // a second is not refused either
}

TEST_CASE("project lock: a name near the 255-byte limit gets a lock file that fits", "[lock]") {
  const fs::path dir = scratch("long");
  const fs::path project = dir / (std::string(250, 'q') + ".json");
  std::optional<ProjectLock> lock = ProjectLock::acquire(project);
  REQUIRE(lock);
  CHECK(lock->held());
  CHECK(lockPathFor(project).filename().string().size() <= 255);
  CHECK_FALSE(ProjectLock::acquire(project));
  lock.reset();
  fs::remove_all(dir);
}

TEST_CASE("project lock: a lock file removed by hand and made again is not removed by the first",
          "[lock]") {
  const fs::path dir = scratch("replaced");
  const fs::path project = dir / "p.json";
  std::optional<ProjectLock> first = ProjectLock::acquire(project);
  REQUIRE(first);
  fs::remove(lockPathFor(project));  // e.g. a `git clean` while the studio runs
  std::optional<ProjectLock> second = ProjectLock::acquire(project);
  REQUIRE(second);
  REQUIRE(second->held());
  first.reset();  // must leave the second's file alone
  CHECK(fs::exists(lockPathFor(project)));
  CHECK_FALSE(ProjectLock::acquire(project));
  second.reset();
  fs::remove_all(dir);
}

TEST_CASE("project lock: another spelling or a link to the file is the same project", "[lock]") {
  const fs::path dir = scratch("spellings");
  const fs::path project = dir / "p.json";
  std::ofstream(project) << "{}";
  fs::create_symlink(project, dir / "link.json");
  std::optional<ProjectLock> lock = ProjectLock::acquire(project);
  REQUIRE(lock);
  CHECK_FALSE(ProjectLock::acquire(dir / "." / "p.json"));
  CHECK_FALSE(ProjectLock::acquire(dir / "link.json"));
  // A new project (no file yet) by two spellings too.
  std::optional<ProjectLock> fresh = ProjectLock::acquire(dir / "new.json");
  REQUIRE(fresh);
  CHECK_FALSE(ProjectLock::acquire(dir / "sub" / ".." / "new.json"));
  fs::remove_all(dir);
}
