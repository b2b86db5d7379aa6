// Autosave and crash recovery of studio projects (DESIGN §6: a user's work is never lost). The
// studio writes the project beside its file as "FILE.autosave" every minute and after every
// generation (atomically, core/project_file.h: a write killed half-way leaves the previous
// autosave whole), removes it after a successful save, and at start offers the autosave when it
// is newer than the project: after a crash, or after quitting without saving.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "core/studio_project.h"

namespace xmogen {

std::filesystem::path autosavePathFor(const std::filesystem::path& project);

void writeAutosave(const std::filesystem::path& project, const Project& state);

// Removes the autosave of `project` (after the project itself was saved); no error when absent.
void discardAutosave(const std::filesystem::path& project);

// The autosave to offer at start: it exists, is newer than the project file (or the project file
// does not exist) and loads as a valid project. Otherwise nullopt, with the reason in `why` when
// an autosave exists but is not offered (a damaged one is never offered, nor deleted).
std::optional<std::filesystem::path> recoveryFor(const std::filesystem::path& project,
                                                 std::string* why = nullptr);

// The autosave beside `project` when it exists and is newer than the project file (or the
// project file does not exist), whether it loads or not: work of an earlier session that nobody
// answered for, which no write may replace or remove (a damaged one too: it may be mended by
// hand).
std::optional<std::filesystem::path> unansweredAutosave(const std::filesystem::path& project);

}  // namespace xmogen
