// Base64 (RFC 4648, standard alphabet, '=' padding) for binary data inside JSON documents: a
// project file keeps each take's joint positions as base64 float32 (core/project_file.h).
#pragma once

#include <string>
#include <string_view>

namespace xmogen {

std::string base64Encode(std::string_view bytes);

// Throws std::invalid_argument naming the first bad character's offset, or a length that is not a
// multiple of 4. Whitespace is not accepted.
std::string base64Decode(std::string_view text);

}  // namespace xmogen
