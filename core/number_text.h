// Numbers read from text (command-line options, file fields), whole-string: the text is the number
// and nothing else. std::stoi/stod read the start of "2a" as 2, throw a bare "stoi" on overflow and
// read "nan" and "inf", against which every range check compares false.
#pragma once

#include <optional>
#include <string>

namespace xmogen {

// A decimal integer in long long's range (leading whitespace and a sign allowed, as strtoll).
std::optional<long long> parseWholeNumber(const std::string& text);
// A finite floating-point number.
std::optional<double> parseFiniteNumber(const std::string& text);

}  // namespace xmogen
