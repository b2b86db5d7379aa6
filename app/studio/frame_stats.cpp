#include "app/studio/frame_stats.h"

#include <algorithm>
#include <cmath>

namespace xmogen::studio {

FrameTimeStats frameTimeStats(std::vector<double> ms) {
  FrameTimeStats s;
  s.frames = static_cast<int>(ms.size());
  if (ms.empty()) return s;
  std::sort(ms.begin(), ms.end());
  auto rank = [&](double p) {
    const size_t k = static_cast<size_t>(std::ceil(p * static_cast<double>(ms.size()) - 1e-9));
    return ms[std::clamp<size_t>(k, 1, ms.size()) - 1];
  };
  s.p50_ms = rank(0.50);
  s.p90_ms = rank(0.90);
  s.p99_ms = rank(0.99);
  s.max_ms = ms.back();
  return s;
}

}  // namespace xmogen::studio
