#include "core/prompt_check.h"

#include <cstdint>
#include <cstdio>
#include <stdexcept>

namespace xmogen {

namespace {

// Length of the UTF-8 sequence starting at `i` and its code point, or 0 when it is malformed
// (bad lead byte, truncated, bad continuation, overlong, surrogate or beyond U+10FFFF).
size_t decodeUtf8(std::string_view s, size_t i, uint32_t* code) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  size_t n;
  uint32_t cp, min;
  if (c < 0x80) {
    *code = c;
    return 1;
  } else if ((c & 0xE0) == 0xC0) {
    n = 2, cp = c & 0x1F, min = 0x80;
  } else if ((c & 0xF0) == 0xE0) {
    n = 3, cp = c & 0x0F, min = 0x800;
  } else if ((c & 0xF8) == 0xF0) {
    n = 4, cp = c & 0x07, min = 0x10000;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    if ((b(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b(i + k) & 0x3F);
  }
  if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  *code = cp;
  return n;
}

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

}  // namespace

std::string checkPrompt(std::string_view prompt) {
  size_t chars = 0;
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
  if (begin == end)
    throw std::invalid_argument(
        "prompt: expected a description, got an empty or whitespace-only prompt");
  return std::string(prompt.substr(begin, end - begin));
}

}  // namespace xmogen
