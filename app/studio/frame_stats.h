// Frame-time percentiles for `xmogen-studio --bench`.
#pragma once

#include <vector>

namespace xmogen::studio {

struct FrameTimeStats {
  int frames = 0;
  double p50_ms = 0, p90_ms = 0, p99_ms = 0, max_ms = 0;
};

// Nearest-rank percentiles of frame times in milliseconds (all zero for none): the p-th is the
// smallest time that at least p% of the frames do not exceed.
FrameTimeStats frameTimeStats(std::vector<double> frame_ms);

}  // namespace xmogen::studio
