// Medians of samples, shared by importers (bone lengths), the rotation solver and benchmarks.
#pragma once

#include <algorithm>
#include <vector>

namespace xmogen {

// The upper middle element (v[n/2] of the sorted values): always one of the samples, which is
// what a bone length taken from a clip should be. 0 for no samples.
inline double upperMedian(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The conventional median (mean of the two middle values for an even count); 0 for no samples.
inline double median(std::vector<double> v) {
  const size_t n = v.size();
  if (n == 0) return 0;
  std::sort(v.begin(), v.end());
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace xmogen
