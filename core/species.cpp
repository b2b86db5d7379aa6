#include "core/species.h"

#include <algorithm>

namespace xmogen {

bool Species::hasGait(std::string_view name) const {
  return std::find(gait.gaits.begin(), gait.gaits.end(), name) != gait.gaits.end();
}

}  // namespace xmogen
