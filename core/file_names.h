// File names the project derives from a user's (an autosave beside a project, an autosave kept
// aside): a name may be 255 bytes on Linux's file systems (NAME_MAX), so one that fits may leave
// no room for a suffix, and "FILE.autosave" would fail with "File name too long".
#pragma once

#include <string>

namespace xmogen {

constexpr size_t kMaxFileNameBytes = 255;

// `name` + `suffix` when it fits in kMaxFileNameBytes. Otherwise `name` is cut to fit, between
// UTF-8 characters, and "~" and 8 hex digits of its sha256 go before the suffix: the result is
// the same for the same name (a later session finds the autosave again) and differs for two
// names that share the part kept.
std::string fileNameWithSuffix(const std::string& name, const std::string& suffix);

}  // namespace xmogen
