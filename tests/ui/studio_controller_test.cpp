// ui/studio_controller.h: the studio's document operations, its background jobs and its files,
// without a window.
#include "ui/studio_controller.h"

#include <sys/wait.h>
#include <unistd.h>
#include <chrono>
#include <csignal>
#include <thread>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/project_autosave.h"
#include "studio_fixtures.h"

namespace xmogen::ui {
namespace {

namespace fs = std::filesystem;

GenerateRequest quickRequest(const std::string& prompt, const std::string& species,
                             int variants = 1) {
  GenerateRequest r;
  r.prompt = prompt;
  r.species = species;
  r.frames = 40;
  r.variants = variants;
  r.quality = QualityPreset::kDraft;
  return r;
}

TEST_CASE("generation, regeneration of a mask and a transition each add a take",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_controller_jobs");
  fs::create_directories(dir);
  // The bundle's guidance (2.5) differs from the one asked for (4): a take records what sampled
  // it, the request's for a generation, the bundle's for an edit and a transition.
  StudioController c(test::openShippedModelWithGuidance(dir / "model", 2.5), dir / "p.json");
  GenerateRequest request = quickRequest("a tiger walks forward", "tiger", 2);
  request.guidance = 4.0;
  c.generate(request);
  // The live preview shows the iterations as they fill in, then goes when the takes arrive.
  int last_iteration = 0;
  while (c.busy()) {
    const StudioController::LivePreview live = c.livePreview();
    if (live.clip) {
      CHECK(live.clip->frames == 40);
      CHECK(live.iterations == c.service()->iterations(QualityPreset::kDraft));
      last_iteration = std::max(last_iteration, live.iteration);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  CHECK(last_iteration >= 1);
  c.waitForJobs();
  CHECK_FALSE(c.livePreview().clip);
  INFO((c.messages().empty() ? "" : c.messages().back()));
  REQUIRE(c.project().takes.size() == 2);
  CHECK(c.project().takes[0].seed + 1 == c.project().takes[1].seed);
  CHECK(c.project().takes[0].track != c.project().takes[1].track);
  CHECK(c.planOf(c.project().takes[0]) == BodyPlan::kQuadruped);
  CHECK(c.project().takes[0].guidance == 4.0);

  // Regenerate frames 12..27 of take 1: a new edited take, the other frames kept bit for bit.
  c.selectTake(1);
  c.setMask(1, {12, 28});
  c.regenerateMask("a tiger jumps", 5, QualityPreset::kDraft);
  c.waitForJobs();
  REQUIRE(c.project().takes.size() == 3);
  const Take& edited = c.project().takes[2];
  const Take& source = c.project().takes[0];
  CHECK(edited.origin == TakeOrigin::kEdited);
  CHECK(edited.sources == std::vector<int>{1});
  CHECK(edited.guidance == 2.5);
  REQUIRE(edited.frames() == source.frames());
  for (int t : {0, 5, 11, 28, 39})
    for (int j = 0; j < kNumJoints; ++j)
      CHECK((edited.motion->joint(t, j) - source.motion->joint(t, j)).norm() == 0);
  double moved = 0;
  for (int t = 12; t < 28; ++t)
    moved += (edited.motion->joint(t, 0) - source.motion->joint(t, 0)).norm();
  CHECK(moved > 0);

  // Transition take 1 -> take 2 with a 16-frame bridge.
  c.transition(1, 2, 16, "", 3, QualityPreset::kDraft);
  c.waitForJobs();
  REQUIRE(c.project().takes.size() == 4);
  CHECK(c.project().takes[3].origin == TakeOrigin::kTransition);
  CHECK(c.project().takes[3].guidance == 2.5);
  CHECK(c.project().takes[3].frames() > 60);

  // Undo removes the transition, redo brings it back.
  CHECK(c.undo());
  CHECK(c.project().takes.size() == 3);
  CHECK(c.redo());
  CHECK(c.project().takes.size() == 4);

  // While a generation is on its way, undo and redo wait for it: its takes would land on the
  // undone state and drop the redo step (the transition), which nobody asked to lose.
  c.generate(quickRequest("a tiger jumps", "tiger", 1));
  CHECK(c.takeJobPending() == "generate");
  CHECK_FALSE(c.undo());
  CHECK_THAT(c.messages().back(), Catch::Contains("undo: a generate job is running"));
  CHECK(c.project().takes.size() == 4);
  c.waitForJobs();
  CHECK(c.takeJobPending().empty());
  REQUIRE(c.project().takes.size() == 5);
  CHECK(c.undo());
  CHECK(c.undo());
  CHECK(c.project().takes.size() == 3);
  CHECK(c.redo());
  CHECK(c.redo());
  CHECK(c.project().takes.size() == 5);  // the transition and the new take, both still there
  fs::remove_all(dir);
}

TEST_CASE("export writes each format in the background, the range when asked",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_controller_export");
  StudioController c(nullptr, test::writeProjectOf(dir, 1, 60));
  c.open(dir / "project.json");
  for (const char* name : {"t.glb", "t.bvh", "t.npy", "t.gif", "t.png"})
    c.exportTake(1, dir / name, 30);
  c.exportTake(1, dir / "part.npy", 20, FrameSpan{10, 25});
  c.waitForJobs();
  for (const char* name : {"t.glb", "t.bvh", "t.npy", "t.gif", "t.png", "part.npy"}) {
    INFO(name);
    CHECK(fs::file_size(dir / name) > 100);
  }
  // .npy: 20 fps as asked, 15 frames of the range: header + 15 * 25 * 3 float32.
  CHECK(fs::file_size(dir / "part.npy") < fs::file_size(dir / "t.npy"));
  // A file it cannot write is a message, not a crash.
  c.exportTake(1, dir / "t.xyz", 30);
  c.waitForJobs();
  CHECK_THAT(c.messages().back(), Catch::Contains("t.xyz") && Catch::Contains(".png"));
  // A folder that does not exist yet (the panel's default out/take.glb on a fresh checkout).
  c.exportTake(1, dir / "out" / "take.glb", 30);
  c.waitForJobs();
  CHECK(fs::file_size(dir / "out" / "take.glb") > 100);
  fs::remove_all(dir);
}

TEST_CASE("a corrupt project is refused with its reason, the open one kept, the file untouched",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_controller_corrupt");
  StudioController c(nullptr, test::writeProjectOf(dir, 2));
  c.open(dir / "project.json");
  REQUIRE(c.project().takes.size() == 2);
  const fs::path bad = dir / "bad.json";
  writeFileAtomically(bad, "{\"version\": 1, \"takes\": [ {\"id\": 1} ]");
  const std::string bytes = readFile(bad);
  c.open(bad);
  CHECK(c.project().takes.size() == 2);
  CHECK(c.projectPath() == dir / "project.json");
  CHECK_THAT(c.messages().back(), Catch::Contains("bad.json"));
  CHECK(readFile(bad) == bytes);
  fs::remove_all(dir);
}

TEST_CASE("autosave: every minute when dirty, offered after a crash, removed by a save",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_controller_autosave");
  const fs::path project = test::writeProjectOf(dir, 1);
  {
    StudioController c(nullptr, project);
    c.open(project);
    c.tick(61);
    c.flushWrites();
    CHECK_FALSE(fs::exists(autosavePathFor(project)));  // clean: nothing to autosave
    c.setStatus(1, TakeStatus::kAccepted);
    c.tick(30);
    c.flushWrites();
    CHECK_FALSE(fs::exists(autosavePathFor(project)));
    c.tick(31);
    c.flushWrites();
    REQUIRE(fs::exists(autosavePathFor(project)));
  }  // "crash": the controller goes without saving
  StudioController again(nullptr, project);
  again.open(project);
  const auto offer = again.recoveryOffer();
  REQUIRE(offer.has_value());
  again.recover(*offer);
  CHECK(again.project().takes[0].status == TakeStatus::kAccepted);
  CHECK(again.history().dirty());
  again.save();
  again.flushWrites();
  CHECK_FALSE(again.history().dirty());
  CHECK_FALSE(fs::exists(autosavePathFor(project)));
  CHECK(loadProject(project).takes[0].status == TakeStatus::kAccepted);
  fs::remove_all(dir);
}

TEST_CASE("a studio killed in the middle of autosaving leaves the last good autosave",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_controller_kill");
  // Big takes, so one autosave takes long enough to be killed half-way.
  const fs::path project = test::writeProjectOf(dir, 6, 2000);
  {
    StudioController c(nullptr, project);
    c.open(project);
    c.setStatus(1, TakeStatus::kAccepted);
    c.autosaveNow();  // the last good autosave
  }
  const Project good = loadProject(autosavePathFor(project));
  int ready[2];
  REQUIRE(pipe(ready) == 0);
  const pid_t child = fork();
  if (child == 0) {
    StudioController c(nullptr, project);
    c.open(project);
    for (int k = 0;; ++k) {  // keep autosaving different states until killed
      c.setStatus(1 + k % 6, k % 2 ? TakeStatus::kRejected : TakeStatus::kAccepted);
      c.autosaveNow();
      if (k > 0) continue;
      c.flushWrites();
      if (write(ready[1], "x", 1) != 1) _exit(1);  // one whole autosave is down
    }
  }
  // Killed after its first autosave, in the middle of one of the next ones.
  char byte = 0;
  REQUIRE(read(ready[0], &byte, 1) == 1);
  usleep(30000);
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  // Whatever the child was writing, the autosave on disk is one whole, loadable state.
  std::string why;
  const auto offer = recoveryFor(project, &why);
  INFO(why);
  REQUIRE(offer.has_value());
  const Project recovered = loadProject(*offer);
  CHECK(recovered.takes.size() == good.takes.size());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace xmogen::ui
