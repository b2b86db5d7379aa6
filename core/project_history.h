// Undo and redo of every edit of a studio Project (core/studio_project.h). Each edit records the
// whole project as it is after the edit: a snapshot copies the takes' metadata and shares their
// motion, so a hundred undo levels of a project with fifty takes cost a few hundred kilobytes,
// and undo can never disagree with what an edit did (no inverse operations to get wrong).
#pragma once

#include <cstdint>
#include <deque>
#include <string>

#include "core/studio_project.h"

namespace xmogen {

class ProjectHistory {
 public:
  // `initial` is the state undo returns to at the bottom; max_undo >= 1 edits are kept.
  explicit ProjectHistory(Project initial = {}, size_t max_undo = 256);

  const Project& current() const { return states_[index_].project; }

  // Records `next` as the result of the edit `label` ("Generate take 3", "Accept take 2"): it
  // becomes current, whatever could be redone is dropped, and past max_undo the oldest state goes.
  void commit(std::string label, Project next);

  bool canUndo() const { return index_ > 0; }
  bool canRedo() const { return index_ + 1 < states_.size(); }
  // The edit undo / redo would take back / repeat; empty when there is none.
  std::string undoLabel() const;
  std::string redoLabel() const;
  bool undo();  // false when there is nothing to undo
  bool redo();  // false when there is nothing to redo

  // Unsaved changes: the current state is not the one markSaved last saw (undoing back to the
  // saved state makes the project clean again).
  bool dirty() const { return states_[index_].serial != saved_serial_; }
  void markSaved() { saved_serial_ = states_[index_].serial; }
  // The current state's revision: unique among this history's states (0: the initial one).
  uint64_t revision() const { return states_[index_].serial; }
  // Marks the state of `revision` as the saved one: a save of a snapshot taken earlier, so the
  // edits made since stay dirty. A revision no longer kept leaves every state dirty.
  void markSaved(uint64_t revision) { saved_serial_ = revision; }

  size_t undoDepth() const { return index_; }

 private:
  struct State {
    std::string label;  // the edit that produced this state (empty for the initial one)
    Project project;
    uint64_t serial;  // unique per state, for dirty()
  };
  std::deque<State> states_;
  size_t index_ = 0;
  size_t max_undo_;
  uint64_t next_serial_ = 1;
  uint64_t saved_serial_ = 0;
};

}  // namespace xmogen
