// xmogen-studio's files as a user's scripts meet them: a file name that holds ": " is a name,
// not an error; a field a script sets is in the save that follows it and in the autosave if it
// quits unsaved; opening a project and saving it changes nothing in its draft.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/project_autosave.h"
#include "core/project_file.h"
#include "core/project_lock.h"
#include "rest_take_project.h"
#include "run_command.h"
#include "test_paths.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

std::string studioExe() { return XMOGEN_STUDIO_EXE; }

void writeText(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The studio headless on `project` with no model, running `script` (written to the folder), from
// the project's folder with the project named as a user types it there (a relative path).
test::CommandResult runStudio(const fs::path& project, const std::string& script) {
  const fs::path dir = project.parent_path();
  writeText(dir / "run.script", script);
  return test::runCommand("cd '" + dir.string() + "' && " + studioExe() + " --project '" +
                          project.filename().string() + "' --threads 1 --model no_model" +
                          " --headless --script run.script");
}

}  // namespace

TEST_CASE("studio: a project or a Save As whose name holds ': ' opens and saves", "[studio]") {
  const fs::path dir = test::freshTempPath("studio_files_colon");
  fs::create_directories(dir);
  const fs::path project = dir / "shot: one.json";
  test::writeRestTakeProject(project);
  auto r = runStudio(project, "accept\nsave \"take two: final.json\"\n");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("studio: opened shot: one.json"));
  CHECK_THAT(r.output, Catch::Contains("studio: saved take two: final.json"));
  CHECK(loadProject(dir / "take two: final.json").takes[0].status == TakeStatus::kAccepted);
  fs::remove_all(dir);
}

TEST_CASE("studio: fields a script sets are saved by the next save, and autosaved on quitting",
          "[studio]") {
  const fs::path dir = test::freshTempPath("studio_files_fields");
  fs::create_directories(dir);
  const fs::path project = dir / "p.json";
  test::writeRestTakeProject(project);
  auto r = runStudio(project, "prompt hello world\nspecies okapi\nsave\n");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  Project saved = loadProject(project);
  REQUIRE(saved.draft.has_value());
  CHECK(saved.draft->prompt == "hello world");
  CHECK(saved.draft->species == "okapi");
  CHECK_FALSE(fs::exists(autosavePathFor(project)));

  // Typed and not saved: the autosave on the way out keeps it.
  r = runStudio(project, "prompt a lynx sits\nframes-run 2\n");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  REQUIRE(fs::exists(autosavePathFor(project)));
  const Project autosaved = loadProject(autosavePathFor(project));
  REQUIRE(autosaved.draft.has_value());
  CHECK(autosaved.draft->prompt == "a lynx sits");
  CHECK(loadProject(project).draft->prompt == "hello world");
  fs::remove_all(dir);
}

TEST_CASE("studio: opening a project changes nothing in its draft, an auto length included",
          "[studio]") {
  const fs::path dir = test::freshTempPath("studio_files_draft");
  fs::create_directories(dir);
  for (int frames : {0, 82}) {
    INFO("draft frames " << frames);
    const fs::path project = dir / ("p" + std::to_string(frames) + ".json");
    ProjectDraft d;
    d.prompt = "a tiger walks";
    d.species = "tiger";
    d.frames = frames;  // 0: the length the model predicts; 82: not whole tokens
    test::writeRestTakeProject(project, d);
    const std::string before = readFile(project);
    const auto r = runStudio(project, "frames-run 3\n");
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK_FALSE(fs::exists(autosavePathFor(project)));  // nothing unsaved to keep
    CHECK_THAT(r.output, !Catch::Contains("unsaved changes kept"));
    CHECK(readFile(project) == before);
  }
  fs::remove_all(dir);
}

// Found by review: two studios on one project saved over each other's takes with exit 0. The
// second is refused before it loads anything; a holder that is gone leaves no lock behind.
TEST_CASE("studio: a project another studio has open is refused at start, and writes nothing",
          "[studio]") {
  const fs::path dir = test::freshTempPath("studio_files_locked");
  fs::create_directories(dir);
  const fs::path project = dir / "p.json";
  test::writeRestTakeProject(project);
  const std::string before = readFile(project);
  {
    // As the first studio holds it (core/project_lock.h): this process here.
    std::optional<ProjectLock> first = ProjectLock::acquire(project);
    REQUIRE(first);
    REQUIRE(first->held());
    const test::CommandResult r = runStudio(project, "accept\nsave\n");
    INFO(r.output);
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.output, Catch::Contains("p.json is open in another studio (pid " +
                                         std::to_string(::getpid()) + ")") &&
                             Catch::Contains("not starting"));
    CHECK(readFile(project) == before);
    CHECK_FALSE(fs::exists(autosavePathFor(project)));
  }
  const test::CommandResult r = runStudio(project, "select 1\naccept\nsave\n");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(loadProject(project).takes[0].status == TakeStatus::kAccepted);
  fs::remove_all(dir);
}

TEST_CASE("studio: a script's save onto another existing project needs 'replace'", "[studio]") {
  const fs::path dir = test::freshTempPath("studio_files_replace");
  fs::create_directories(dir);
  const fs::path project = dir / "p.json", other = dir / "other.json";
  test::writeRestTakeProject(project);
  test::writeRestTakeProject(other);
  const std::string other_before = readFile(other);
  test::CommandResult r = runStudio(project, "select 1\naccept\nsave other.json\n");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("exists and is not this project"));
  CHECK(readFile(other) == other_before);
  r = runStudio(project, "save other.json maybe\n");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("expected 'replace' after the path"));
  r = runStudio(project, "select 1\naccept\nsave other.json replace\n");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(loadProject(other).takes[0].status == TakeStatus::kAccepted);
  fs::remove_all(dir);
}

TEST_CASE("studio: a script renames and deletes the selected take", "[studio]") {
  const fs::path dir = test::freshTempPath("studio_files_delete");
  fs::create_directories(dir);
  const fs::path project = dir / "p.json";
  test::writeRestTakeProject(project);
  test::CommandResult r = runStudio(project, "select 1\nrename the rest pose\nsave\n");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(loadProject(project).takes[0].name == "the rest pose");
  r = runStudio(project, "select 1\ndelete\nsave\n");
  CHECK(r.exit_code == 0);
  CHECK(loadProject(project).takes.empty());
  r = runStudio(project, "delete\n");  // nothing selected now
  CHECK(r.exit_code == 1);
  fs::remove_all(dir);
}
