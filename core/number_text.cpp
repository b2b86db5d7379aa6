#include "core/number_text.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace xmogen {

std::optional<long long> parseWholeNumber(const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end == text.c_str() || *end != '\0' || errno == ERANGE) return std::nullopt;
  return v;
}

std::optional<double> parseFiniteNumber(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == text.c_str() || *end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace xmogen
