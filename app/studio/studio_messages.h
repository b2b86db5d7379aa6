// Follows StudioController::messages() (a list capped at its newest 200): which messages are new
// since the last look, and which of them are errors (as the controller said them: sayError).
#pragma once

#include <string>
#include <vector>

#include "ui/studio_controller.h"

namespace xmogen::studio {

struct StudioMessage {
  std::string text;
  bool error = false;  // a failure ("save: ...", "generate: ..."), not a success
};

class MessageCursor {
 public:
  // The messages added since the last call (all of them the first time).
  std::vector<StudioMessage> next(const ui::StudioController& controller);

 private:
  size_t seen_ = 0;
  std::string last_;  // the newest message seen, to resync after the cap dropped old ones
};

}  // namespace xmogen::studio
