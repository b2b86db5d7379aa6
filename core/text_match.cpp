#include "core/text_match.h"

#include <algorithm>
#include <cctype>

namespace xmogen {

// Optimal-string-alignment distance: Levenshtein plus adjacent transpositions, the most common
// typing slip ("tigre" -> "tiger" is one edit).
int editDistance(const std::string& a, const std::string& b) {
  auto eq = [](char x, char y) {
    return std::tolower(static_cast<unsigned char>(x)) ==
           std::tolower(static_cast<unsigned char>(y));
  };
  const size_t w = b.size() + 1;
  std::vector<int> d((a.size() + 1) * w);
  for (size_t i = 0; i <= a.size(); ++i) d[i * w] = static_cast<int>(i);
  for (size_t j = 0; j <= b.size(); ++j) d[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    for (size_t j = 1; j <= b.size(); ++j) {
      int v = std::min({d[(i - 1) * w + j] + 1, d[i * w + j - 1] + 1,
                        d[(i - 1) * w + j - 1] + (eq(a[i - 1], b[j - 1]) ? 0 : 1)});
      if (i > 1 && j > 1 && eq(a[i - 1], b[j - 2]) && eq(a[i - 2], b[j - 1]))
        v = std::min(v, d[(i - 2) * w + j - 2] + 1);
      d[i * w + j] = v;
    }
  }
  return d[a.size() * w + b.size()];
}

std::vector<std::string> nearestStrings(const std::string& query,
                                        const std::vector<std::string>& candidates,
                                        size_t max_results) {
  std::vector<std::pair<int, size_t>> scored;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const std::string& c = candidates[i];
    const int d = editDistance(query, c);
    const bool contains = !query.empty() && c.find(query) != std::string::npos;
    const int limit = static_cast<int>(std::max(query.size(), c.size()) / 3);
    if (d <= limit || contains) scored.push_back({contains ? std::min(d, 1) : d, i});
  }
  std::stable_sort(scored.begin(), scored.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::string> out;
  for (const auto& [d, i] : scored) {
    if (out.size() >= max_results) break;
    if (std::find(out.begin(), out.end(), candidates[i]) == out.end()) out.push_back(candidates[i]);
  }
  return out;
}

}  // namespace xmogen
