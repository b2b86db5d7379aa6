// ui/project_writer.h: saves and autosaves written by a thread of their own, in order, with a
// waiting autosave replaced by a newer one; and how the studio controller applies their outcomes.
#include "ui/project_writer.h"

#include <chrono>
#include <fstream>
#include <future>
#include <mutex>
#include <thread>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/project_autosave.h"
#include "studio_fixtures.h"

namespace xmogen::ui {
namespace {

namespace fs = std::filesystem;
using Kind = ProjectWriter::Kind;

// A one-take project whose take's seed tells the states apart.
Project stateOf(uint64_t seed) {
  Project p;
  Take take = test::restTake("take", 10);
  take.seed = seed;
  p.add(std::move(take));
  return p;
}

uint64_t seedIn(const fs::path& file) { return loadProject(file).takes.at(0).seed; }

// Holds the writer's worker in its first task until release(), and records what ran.
struct Gate {
  std::promise<void> open;
  std::shared_future<void> opened = open.get_future().share();
  std::mutex mutex;
  std::vector<std::string> ran;  // "autosave q.json 1"
  bool first = true;

  ProjectWriter::Hook hook() {
    return [this](Kind kind, const fs::path& project, const ProjectWriter::Stamp& stamp) {
      bool hold = false;
      {
        std::lock_guard<std::mutex> lock(mutex);
        ran.push_back(std::string(kind == Kind::kSave       ? "save "
                                  : kind == Kind::kAutosave ? "autosave "
                                                            : "discard ") +
                      project.filename().string() + " " + std::to_string(stamp.revision));
        hold = first;
        first = false;
      }
      if (hold) opened.wait();
    };
  }
  // Until the worker is inside its first task.
  void waitHeld() {
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (!ran.empty()) return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  std::vector<std::string> log() {
    std::lock_guard<std::mutex> lock(mutex);
    return ran;
  }
};

TEST_CASE("project writer: tasks run in order, a waiting autosave gives way to a newer one",
          "[studio][ui]") {
  const auto dir = test::freshTempPath("project_writer_order");
  fs::create_directories(dir);
  const fs::path p = dir / "p.json", q = dir / "q.json", r = dir / "r.json";
  Gate gate;
  {
    ProjectWriter w(gate.hook());
    w.autosave(q, stateOf(1), {0, 1});  // runs first and holds the worker
    gate.waitHeld();
    w.autosave(p, stateOf(2), {0, 2});  // waits...
    w.autosave(p, stateOf(3), {0, 3});  // ...and gives way to this one
    w.save(p, stateOf(4), {0, 4});      // after autosave 3, whose file it removes
    w.autosave(r, stateOf(5), {0, 5});  // waits...
    w.save(r, stateOf(6), {0, 6});
    w.autosave(r, stateOf(7), {0, 7});  // ...gives way to this one, which runs after the save
    w.autosave(q, stateOf(8), {0, 8});  // q's first one is running, not waiting: both run
    CHECK(w.busy());
    gate.open.set_value();
    w.waitIdle();
    CHECK_FALSE(w.busy());
    CHECK(gate.log() == std::vector<std::string>{"autosave q.json 1", "autosave p.json 3",
                                                 "save p.json 4", "save r.json 6",
                                                 "autosave r.json 7", "autosave q.json 8"});
    const auto results = w.poll();
    REQUIRE(results.size() == 6);
    std::vector<uint64_t> revisions;
    for (const auto& result : results) {
      CHECK(result.error.empty());
      revisions.push_back(result.stamp.revision);
    }
    CHECK(revisions == std::vector<uint64_t>{1, 3, 4, 6, 7, 8});
    CHECK(results[2].kind == Kind::kSave);
    CHECK(results[2].project == p);
    CHECK(w.poll().empty());
  }
  CHECK(seedIn(p) == 4);
  CHECK_FALSE(fs::exists(autosavePathFor(p)));
  CHECK(seedIn(r) == 6);
  CHECK(seedIn(autosavePathFor(r)) == 7);  // asked for after the save: it stays
  CHECK(seedIn(autosavePathFor(q)) == 8);
  fs::remove_all(dir);
}

TEST_CASE(
    "project writer: a save skips an autosave of its own state, and the writer finishes "
    "its queue when it goes",
    "[studio][ui]") {
  const auto dir = test::freshTempPath("project_writer_discard");
  fs::create_directories(dir);
  const fs::path p = dir / "p.json", q = dir / "q.json";
  Gate gate;
  {
    ProjectWriter w(gate.hook());
    w.autosave(q, stateOf(1), {0, 1});  // holds the worker
    gate.waitHeld();
    w.save(p, stateOf(2), {0, 2});
    // The state just saved, autosaved again (the studio's project is dirty until the save's
    // result is polled): skipped, there is nothing to recover.
    w.autosave(p, stateOf(2), {0, 2});
    // q saved elsewhere (save as): its autosave goes, and a copy of the saved state is skipped.
    w.save(dir / "q2.json", stateOf(3), {0, 3}, {q});
    w.autosave(q, stateOf(3), {0, 3});
    gate.open.set_value();
  }  // destroyed with all of it still queued: every task runs first
  CHECK(gate.log().size() == 5);
  CHECK(seedIn(p) == 2);
  CHECK_FALSE(fs::exists(autosavePathFor(p)));
  CHECK(seedIn(dir / "q2.json") == 3);
  CHECK_FALSE(fs::exists(autosavePathFor(q)));
  fs::remove_all(dir);
}

TEST_CASE("project writer: a failed write is reported with the file, the old file kept",
          "[studio][ui]") {
  const auto dir = test::freshTempPath("project_writer_fail");
  fs::create_directories(dir);
  writeFileAtomically(dir / "file", "not a folder");
  ProjectWriter w;
  w.save(dir / "file" / "p.json", stateOf(1), {0, 1});
  w.autosave(dir / "file" / "p.json", stateOf(2), {0, 2});
  w.waitIdle();
  const auto results = w.poll();
  REQUIRE(results.size() == 2);
  CHECK_THAT(results[0].error, Catch::Contains((dir / "file" / "p.json").string()));
  CHECK_THAT(results[1].error, Catch::Contains("p.json.autosave"));
  CHECK(readFile(dir / "file") == "not a folder");
  fs::remove_all(dir);
}

// ---- the controller over its writer

TEST_CASE("an edit made while a save is on its way stays unsaved, the file holds the snapshot",
          "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_save_snapshot");
  const fs::path project = test::writeProjectOf(dir, 2);
  StudioController c(nullptr, project);
  c.open(project);
  c.setStatus(1, TakeStatus::kAccepted);
  c.save();
  c.setStatus(2, TakeStatus::kRejected);  // before the save's result is back
  CHECK(c.history().dirty());
  c.flushWrites();
  CHECK_FALSE(c.writing());
  CHECK_THAT(c.messages().back(), Catch::Equals("saved " + project.string()));
  CHECK(c.history().dirty());  // the edit is not in the file
  const Project saved = loadProject(project);
  CHECK(saved.takes[0].status == TakeStatus::kAccepted);
  CHECK(saved.takes[1].status == TakeStatus::kNew);
  // The state the save wrote is the clean one.
  REQUIRE(c.undo());
  CHECK_FALSE(c.history().dirty());
  fs::remove_all(dir);
}

TEST_CASE("a save that cannot be written says why, naming the file, the project stays dirty",
          "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_save_unwritable");
  const fs::path project = test::writeProjectOf(dir, 1);
  writeFileAtomically(dir / "file", "not a folder");
  const fs::path target = dir / "file" / "p.json";
  StudioController c(nullptr, project);
  c.open(project);
  c.setStatus(1, TakeStatus::kAccepted);
  c.saveAs(target);
  c.flushWrites();
  CHECK_THAT(c.messages().back(), Catch::StartsWith("save: ") && Catch::Contains(target.string()));
  CHECK(c.history().dirty());
  CHECK(c.projectPath() == project);
  CHECK_FALSE(fs::exists(target));
  CHECK(loadProject(project).takes[0].status == TakeStatus::kNew);
  fs::remove_all(dir);
}

TEST_CASE("a controller destroyed right after a save leaves the file written", "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_save_quit");
  // Big takes, so the write is still on its way when the controller goes.
  const fs::path project = test::writeProjectOf(dir, 6, 2000);
  {
    StudioController c(nullptr, project);
    c.open(project);
    c.setStatus(3, TakeStatus::kAccepted);
    c.autosaveNow();
    c.save();
  }
  const Project saved = loadProject(project);
  REQUIRE(saved.takes.size() == 6);
  CHECK(saved.takes[2].status == TakeStatus::kAccepted);
  CHECK_FALSE(fs::exists(autosavePathFor(project)));
  fs::remove_all(dir);
}

TEST_CASE("save as: the path moves when the save is back, and so does the autosave",
          "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_save_as");
  const fs::path project = test::writeProjectOf(dir, 2);
  const fs::path other = dir / "other.json";
  StudioController c(nullptr, project);
  c.open(project);
  c.setStatus(1, TakeStatus::kAccepted);
  c.autosaveNow();
  c.saveAs(other);
  CHECK(c.projectPath() == project);  // not before it is written
  // An edit while it is on its way, autosaved where the project still is.
  c.setStatus(2, TakeStatus::kRejected);
  c.autosaveNow();
  c.flushWrites();
  CHECK(c.projectPath() == other);
  CHECK(c.history().dirty());
  CHECK(loadProject(other).takes[1].status == TakeStatus::kNew);
  CHECK_FALSE(fs::exists(autosavePathFor(project)));
  // The edit's autosave lives beside the project's new file.
  REQUIRE(fs::exists(autosavePathFor(other)));
  CHECK(loadProject(autosavePathFor(other)).takes[1].status == TakeStatus::kRejected);
  fs::remove_all(dir);
}

TEST_CASE("Ctrl+S right after a Save As saves where the Save As went, a failed one goes back",
          "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_save_as_then_save");
  const fs::path project = test::writeProjectOf(dir, 2);
  const fs::path other = dir / "other.json";
  StudioController c(nullptr, project);
  c.open(project);
  c.setStatus(1, TakeStatus::kAccepted);
  c.saveAs(other);
  c.setStatus(2, TakeStatus::kRejected);
  c.save();  // before the Save As's result is back
  c.flushWrites();
  CHECK(c.projectPath() == other);
  CHECK_FALSE(c.history().dirty());
  CHECK(loadProject(other).takes[1].status == TakeStatus::kRejected);
  CHECK(loadProject(project).takes[0].status == TakeStatus::kNew);  // left as it was

  // A Save As that fails leaves Ctrl+S saving where the project lives.
  const fs::path blocker = dir / "a_file";
  { std::ofstream(blocker) << "x"; }
  c.setStatus(1, TakeStatus::kRejected);
  c.saveAs(blocker / "cannot.json");
  c.flushWrites();
  CHECK(c.projectPath() == other);
  c.save();
  c.flushWrites();
  CHECK_FALSE(c.history().dirty());
  CHECK(loadProject(other).takes[0].status == TakeStatus::kRejected);
  fs::remove_all(dir);
}

TEST_CASE("a save of the project closed by open() comes back without touching the new one",
          "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_save_then_open");
  const fs::path a = test::writeProjectOf(dir / "a", 1);
  const fs::path b = test::writeProjectOf(dir / "b", 2);
  const fs::path a2 = dir / "a2.json";
  StudioController c(nullptr, a);
  c.open(a);
  c.setStatus(1, TakeStatus::kAccepted);  // the first edit of a's history
  c.saveAs(a2);
  c.open(b);                              // before the save's result is back
  c.setStatus(1, TakeStatus::kRejected);  // the first edit of b's: the same revision number
  c.flushWrites();
  CHECK(c.projectPath() == b);
  CHECK(c.history().dirty());
  CHECK(loadProject(a2).takes[0].status == TakeStatus::kAccepted);
  bool said = false;
  for (const auto& m : c.messages()) said = said || m == "saved " + a2.string();
  CHECK(said);
  // a was saved as a2: no autosave of that state is left beside a (open() autosaved the
  // project it closed, still dirty then).
  CHECK_FALSE(fs::exists(autosavePathFor(a)));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace xmogen::ui
