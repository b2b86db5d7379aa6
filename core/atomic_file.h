// Writes that never leave a half-written file: data goes to a temporary file in the same folder,
// is flushed, and is renamed over the target (rename is atomic on POSIX file systems). A target
// that is a symbolic link is written where the link leads (the link stays), and a file replaced
// keeps its permissions.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace xmogen {

// Throws std::runtime_error naming the path on any failure; the target is then untouched.
void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);

// Reads a whole file; throws std::runtime_error naming the path when it cannot or when the path
// is a folder ("not a file").
std::string readFile(const std::filesystem::path& path);

}  // namespace xmogen
