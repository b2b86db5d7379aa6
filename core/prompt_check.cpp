#include "core/prompt_check.h"

#include <cstdint>
#include <cstdio>
#include <stdexcept>

#include "core/utf8_text.h"

namespace xmogen {

namespace {

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

// Unicode's spaces beyond ASCII (no-break, ideographic, the typographic ones) and the invisible
// format characters that paste in with them (zero-width space and joiners, the byte-order mark):
// a prompt of nothing else says nothing.
bool isBlankCodePoint(uint32_t cp) {
  return cp == ' ' || cp == '\t' || cp == '\n' || cp == 0xA0 || cp == 0x1680 || cp == 0x180E ||
         (cp >= 0x2000 && cp <= 0x200D) || cp == 0x2028 || cp == 0x2029 || cp == 0x202F ||
         cp == 0x205F || cp == 0x2060 || cp == 0x3000 || cp == 0xFEFF;
}

}  // namespace

std::string checkPrompt(std::string_view prompt) {
  size_t chars = 0;
  bool blank = true;
  for (size_t i = 0; i < prompt.size();) {
    uint32_t cp = 0;
    const size_t n = decodeUtf8(prompt, i, &cp);
    if (n == 0)
      throw std::invalid_argument("prompt: invalid UTF-8 at byte offset " + std::to_string(i));
    // C0 and C1 controls and DEL, except tab and newline (a pasted multi-line prompt is fine).
    if ((cp < 0x20 && cp != '\t' && cp != '\n') || (cp >= 0x7F && cp <= 0x9F)) {
      char code[16];
      std::snprintf(code, sizeof code, "U+%04X", static_cast<unsigned>(cp));
      throw std::invalid_argument("prompt: control character " + std::string(code) +
                                  " at byte offset " + std::to_string(i) +
                                  " (only tab and newline are allowed)");
    }
    blank = blank && isBlankCodePoint(cp);
    i += n;
    ++chars;
  }
  if (chars > kMaxPromptChars)
    throw std::invalid_argument("prompt: " + std::to_string(chars) +
                                " characters given, the limit is " +
                                std::to_string(kMaxPromptChars));
  size_t begin = 0, end = prompt.size();
  while (begin < end && isSpace(prompt[begin])) ++begin;
  while (end > begin && isSpace(prompt[end - 1])) --end;
  if (begin == end || blank)
    throw std::invalid_argument(
        "prompt: expected a description, got an empty or whitespace-only prompt");
  return std::string(prompt.substr(begin, end - begin));
}

}  // namespace xmogen
