// Shared bits of the AE / bottleneck / MCM tests: the tiny config and loss-curve summaries.
#pragma once

#include <algorithm>
#include <numeric>
#include <vector>

#include "models/model_config.h"

namespace xmogen::test {

// Mean of the first / last `n` entries of a loss history (single steps are noisy).
inline double headMean(const std::vector<double>& v, size_t n) {
  n = std::min(n, v.size());
  return std::accumulate(v.begin(), v.begin() + n, 0.0) / n;
}
inline double tailMean(const std::vector<double>& v, size_t n) {
  n = std::min(n, v.size());
  return std::accumulate(v.end() - n, v.end(), 0.0) / n;
}

inline ModelConfig tinyConfig(const std::string& bottleneck = "none") {
  ModelConfig c = builtinModelConfig("tiny");
  c.ae.bottleneck = bottleneck;
  return c;
}

}  // namespace xmogen::test
