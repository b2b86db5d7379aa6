#include "core/project_autosave.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <thread>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/project_file.h"
#include "test_paths.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

fs::path freshDir(const std::string& name) {
  const fs::path d = test::freshTempPath("autosave_test_" + name);
  fs::create_directories(d);
  return d;
}

// `takes` takes of `frames` frames each, every position `value` (so a loaded autosave says which
// version it is).
Project projectOf(int takes, int frames, float value) {
  Project p;
  for (int k = 0; k < takes; ++k) {
    Take t;
    t.name = "take";
    auto clip = std::make_shared<MotionClip>(frames);
    std::fill(clip->xyz.begin(), clip->xyz.end(), value);
    t.motion = clip;
    p.add(t);
  }
  return p;
}

}  // namespace

TEST_CASE("autosave: offered when newer than the project, never when damaged or older",
          "[project]") {
  const fs::path dir = freshDir("offer");
  const fs::path project = dir / "walk.xmogen";
  std::string why;
  CHECK_FALSE(recoveryFor(project, &why));  // nothing saved yet
  // Never saved, autosaved: offered (an untitled session that crashed).
  writeAutosave(project, projectOf(1, 10, 1.0f));
  REQUIRE(recoveryFor(project));
  CHECK(loadProject(*recoveryFor(project)).takes.size() == 1);
  // Saved after the autosave: not offered; the save discards it anyway.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  saveProject(project, projectOf(2, 10, 2.0f));
  CHECK_FALSE(recoveryFor(project, &why));
  CHECK_THAT(why, Catch::Contains("not newer"));
  discardAutosave(project);
  CHECK_FALSE(fs::exists(autosavePathFor(project)));
  // Autosaved after the save (work since): offered.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  writeAutosave(project, projectOf(3, 10, 3.0f));
  REQUIRE(recoveryFor(project));
  // A damaged autosave is not offered, and is left for the user to look at.
  writeFileAtomically(autosavePathFor(project), "{\"format\": \"xmogen-project\"");
  CHECK_FALSE(recoveryFor(project, &why));
  CHECK_THAT(why, Catch::Contains("cannot be used") && Catch::Contains(".autosave"));
  CHECK(fs::exists(autosavePathFor(project)));
  fs::remove_all(dir);
}

// The studio can be killed at any moment, also in the middle of an autosave: what is on disk is
// then the previous autosave, whole.
TEST_CASE("autosave: a write killed half-way leaves the last good autosave", "[project]") {
  const fs::path dir = freshDir("killed");
  const fs::path project = dir / "big.xmogen";
  // ~12 MB of motion: each write takes long enough to be killed in the middle.
  const Project first = projectOf(40, 1000, 1.0f);
  writeAutosave(project, first);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    const Project second = projectOf(40, 1000, 2.0f);
    for (;;) writeAutosave(project, second);
  }
  // Kill it while a temporary file of its is being written.
  const fs::path tmp = autosavePathFor(project).string() + ".tmp." + std::to_string(child);
  for (int i = 0; i < 2000 && !fs::exists(tmp); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  CHECK(WIFSIGNALED(status));
  // Its temporary file stays behind when the kill landed mid-write (likely, not certain: the
  // write is most of the child's loop); either way the autosave below must be whole.
  INFO("killed mid-write: " << fs::exists(tmp));
  // The autosave is one of the two complete versions, never a mix or a fragment.
  const auto offered = recoveryFor(project);
  REQUIRE(offered);
  const Project loaded = loadProject(*offered);
  REQUIRE(loaded.takes.size() == 40);
  const float v = loaded.takes[0].motion->xyz[0];
  CHECK((v == 1.0f || v == 2.0f));
  for (const Take& t : loaded.takes)
    CHECK(std::all_of(t.motion->xyz.begin(), t.motion->xyz.end(), [&](float x) { return x == v; }));
  fs::remove_all(dir);
}
