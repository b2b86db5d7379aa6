#include "core/project_history.h"

#include <catch2/catch.hpp>

using namespace xmogen;

namespace {

Take takeOf(const std::string& name, int frames) {
  Take t;
  t.name = name;
  auto clip = std::make_shared<MotionClip>(frames);
  for (size_t i = 0; i < clip->xyz.size(); ++i) clip->xyz[i] = 0.001f * float(i % 997);
  t.motion = clip;
  return t;
}

}  // namespace

TEST_CASE("project history: undo and redo every edit, a new edit drops the redo list",
          "[project]") {
  ProjectHistory h;
  CHECK_FALSE(h.canUndo());
  CHECK_FALSE(h.undo());
  CHECK_FALSE(h.dirty());

  Project p = h.current();
  const int first = p.add(takeOf("walk", 40));
  h.commit("Generate take 1", p);
  p.selected_take = first;
  h.commit("Select take 1", p);
  p.find(first)->status = TakeStatus::kAccepted;
  h.commit("Accept take 1", p);
  CHECK(h.undoDepth() == 3);
  CHECK(h.undoLabel() == "Accept take 1");

  REQUIRE(h.undo());
  CHECK(h.current().find(first)->status == TakeStatus::kNew);
  CHECK(h.redoLabel() == "Accept take 1");
  REQUIRE(h.undo());
  CHECK(h.current().selected_take == 0);
  REQUIRE(h.redo());
  CHECK(h.current().selected_take == first);

  // A new edit where a redo was possible replaces the redo list.
  Project q = h.current();
  q.add(takeOf("run", 30));
  h.commit("Generate take 2", q);
  CHECK_FALSE(h.canRedo());
  CHECK(h.current().takes.size() == 2);
  CHECK(h.current().find(first)->status == TakeStatus::kNew);
  while (h.undo()) {
  }
  CHECK(h.current().takes.empty());
}

TEST_CASE("project history: snapshots share motion, past max_undo the oldest goes, dirty",
          "[project]") {
  ProjectHistory h(Project{}, 3);
  Project p;
  p.add(takeOf("walk", 200));
  h.commit("Generate", p);
  const MotionClip* motion = h.current().takes[0].motion.get();
  for (int i = 0; i < 5; ++i) {
    Project next = h.current();
    next.takes[0].name = "walk " + std::to_string(i);
    h.commit("Rename", next);
  }
  // Every snapshot points at the same frames: an edit copies metadata, not motion.
  CHECK(h.current().takes[0].motion.get() == motion);
  CHECK(h.current().takes[0].motion.use_count() >= 4);
  CHECK(h.undoDepth() == 3);
  int undone = 0;
  while (h.undo()) ++undone;
  CHECK(undone == 3);
  CHECK(h.current().takes[0].name == "walk 1");

  // Saved, edited (dirty), undone back to the saved state (clean again).
  h.markSaved();
  CHECK_FALSE(h.dirty());
  REQUIRE(h.redo());
  CHECK(h.dirty());
  REQUIRE(h.undo());
  CHECK_FALSE(h.dirty());
  CHECK_THROWS_AS(ProjectHistory(Project{}, 0), std::invalid_argument);
}
