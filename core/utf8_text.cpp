#include "core/utf8_text.h"

namespace xmogen {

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

size_t invalidUtf8Offset(std::string_view s) {
  for (size_t i = 0; i < s.size();) {
    uint32_t cp = 0;
    const size_t n = decodeUtf8(s, i, &cp);
    if (n == 0) return i;
    i += n;
  }
  return std::string_view::npos;
}

bool dropUtf8Bom(std::string* first_line) {
  if (first_line->compare(0, 3, "\xEF\xBB\xBF") != 0) return false;
  first_line->erase(0, 3);
  return true;
}

std::string utf8Prefix(std::string_view s, size_t max_chars) {
  size_t end = 0;
  for (size_t chars = 0; chars < max_chars && end < s.size(); ++chars) {
    uint32_t cp = 0;
    const size_t n = decodeUtf8(s, end, &cp);
    if (n == 0) break;
    end += n;
  }
  return std::string(s.substr(0, end));
}

}  // namespace xmogen
