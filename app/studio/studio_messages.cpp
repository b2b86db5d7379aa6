#include "app/studio/studio_messages.h"

namespace xmogen::studio {

std::vector<StudioMessage> MessageCursor::next(const ui::StudioController& controller) {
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
  std::vector<StudioMessage> out;
  for (size_t i = std::min(from, all.size()); i < all.size(); ++i)
    out.push_back({all[i], controller.messageIsError(i)});
  seen_ = all.size();
  if (!all.empty()) last_ = all.back();
  return out;
}

}  // namespace xmogen::studio
