#include "core/project_history.h"

#include <stdexcept>

namespace xmogen {

ProjectHistory::ProjectHistory(Project initial, size_t max_undo) : max_undo_(max_undo) {
  if (max_undo < 1) throw std::invalid_argument("ProjectHistory: expected max_undo >= 1");
  states_.push_back({"", std::move(initial), 0});
}

void ProjectHistory::commit(std::string label, Project next) {
  states_.erase(states_.begin() + static_cast<std::ptrdiff_t>(index_) + 1, states_.end());
  states_.push_back({std::move(label), std::move(next), next_serial_++});
  while (states_.size() > max_undo_ + 1) states_.pop_front();
  index_ = states_.size() - 1;
}

std::string ProjectHistory::undoLabel() const { return canUndo() ? states_[index_].label : ""; }

std::string ProjectHistory::redoLabel() const { return canRedo() ? states_[index_ + 1].label : ""; }

bool ProjectHistory::undo() {
  if (!canUndo()) return false;
  --index_;
  return true;
}

bool ProjectHistory::redo() {
  if (!canRedo()) return false;
  ++index_;
  return true;
}

}  // namespace xmogen
