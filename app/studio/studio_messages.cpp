#include "app/studio/studio_messages.h"

namespace xmogen::studio {

std::vector<std::string> MessageCursor::next(const ui::StudioController& controller) {
  const std::vector<std::string>& all = controller.messages();
  size_t from = seen_;
  if (from > all.size() || (from > 0 && all[from - 1] != last_)) {
    // Old messages were dropped from the front: the new ones follow the last one we saw.
    from = 0;
    for (size_t i = all.size(); i-- > 0;)
      if (all[i] == last_) {
        from = i + 1;
        break;
      }
  }
  std::vector<std::string> out(all.begin() + static_cast<long>(std::min(from, all.size())),
                               all.end());
  seen_ = all.size();
  if (!all.empty()) last_ = all.back();
  return out;
}

bool isErrorMessage(const std::string& message) {
  const size_t colon = message.find(": ");
  if (colon == std::string::npos || colon == 0) return false;
  for (size_t i = 0; i < colon; ++i) {
    const char c = message[i];
    if (!((c >= 'a' && c <= 'z') || c == ' ')) return false;
  }
  return true;
}

}  // namespace xmogen::studio
