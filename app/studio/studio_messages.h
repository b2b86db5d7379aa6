// Follows StudioController::messages() (a list capped at its newest 200): which messages are new
// since the last look, and which of them are errors. The controller writes a failure as
// "LABEL: what" ("generate: no model is loaded", "export: ...", "save: ..."), a success as a
// sentence ("generated 1 take(s) of tiger", "saved FILE").
#pragma once

#include <string>
#include <vector>

#include "ui/studio_controller.h"

namespace xmogen::studio {

class MessageCursor {
 public:
  // The messages added since the last call (all of them the first time).
  std::vector<std::string> next(const ui::StudioController& controller);

 private:
  size_t seen_ = 0;
  std::string last_;  // the newest message seen, to resync after the cap dropped old ones
};

// "LABEL: ..." with a lower-case label of words (a job's or a file action's name).
bool isErrorMessage(const std::string& message);

}  // namespace xmogen::studio
