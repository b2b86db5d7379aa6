// UTF-8 as the project's text fields need it: prompts are checked (core/prompt_check.h), names
// cut from them must stay valid (a take's name is its prompt's first characters), and a project
// file holds only valid UTF-8 (JSON text is UTF-8; nlohmann refuses to write anything else).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace xmogen {

// Length of the UTF-8 sequence starting at byte `i` of `s` and its code point, or 0 when it is
// malformed (bad lead byte, truncated, bad continuation, overlong, surrogate, beyond U+10FFFF).
size_t decodeUtf8(std::string_view s, size_t i, uint32_t* code);

// Byte offset of the first malformed sequence, or std::string_view::npos when `s` is valid.
size_t invalidUtf8Offset(std::string_view s);

// Removes a leading UTF-8 byte-order mark ("\xEF\xBB\xBF", which Windows editors write at the
// start of a text file) from the first line of a file, so that it is not read as part of the
// first file name, caption or header. Returns whether there was one.
bool dropUtf8Bom(std::string* first_line);

// The first `max_chars` characters (code points) of `s`, cut between characters; it stops
// before a malformed sequence, so the result is always valid UTF-8.
std::string utf8Prefix(std::string_view s, size_t max_chars);

}  // namespace xmogen
