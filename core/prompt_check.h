// Validation of a text prompt before it reaches the text tower (`xmogen generate`, `edit`): the
// errors a user can act on, instead of a tokenizer failure or a silently empty condition.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace xmogen {

constexpr size_t kMaxPromptChars = 1000;  // Unicode code points, before trimming

// Returns the prompt without leading and trailing whitespace. Throws std::invalid_argument when
// it is empty or whitespace only, longer than kMaxPromptChars characters (the message gives the
// count and the limit), not valid UTF-8 (the message gives the byte offset of the first bad
// byte), or contains a control character other than tab and newline (offset and code given).
std::string checkPrompt(std::string_view prompt);

}  // namespace xmogen
