#include "core/project_autosave.h"

#include <system_error>

#include "core/file_names.h"
#include "core/project_file.h"

namespace xmogen {

namespace fs = std::filesystem;

// FILE.autosave, or a shortened FILE~HASH.autosave where FILE leaves no room for the suffix
// (core/file_names.h): the same project always finds the same autosave.
fs::path autosavePathFor(const fs::path& project) {
  return project.parent_path() / fileNameWithSuffix(project.filename().string(), ".autosave");
}

void writeAutosave(const fs::path& project, const Project& state) {
  saveProject(autosavePathFor(project), state);
}

void discardAutosave(const fs::path& project) {
  std::error_code ec;
  fs::remove(autosavePathFor(project), ec);
}

std::optional<fs::path> unansweredAutosave(const fs::path& project) {
  const fs::path autosave = autosavePathFor(project);
  std::error_code ec;
  if (!fs::exists(autosave, ec)) return std::nullopt;
  if (fs::exists(project, ec)) {
    const auto saved = fs::last_write_time(project, ec);
    const auto autosaved = fs::last_write_time(autosave, ec);
    if (!ec && autosaved <= saved) return std::nullopt;
  }
  return autosave;
}

std::optional<fs::path> recoveryFor(const fs::path& project, std::string* why) {
  const fs::path autosave = autosavePathFor(project);
  std::error_code ec;
  if (!fs::exists(autosave, ec)) return std::nullopt;
  const auto set = [&](const std::string& text) {
    if (why) *why = text;
  };
  if (!unansweredAutosave(project)) {
    set(autosave.string() + " is not newer than the project");
    return std::nullopt;
  }
  try {
    loadProject(autosave);
  } catch (const std::exception& e) {
    set(std::string("the autosave cannot be used: ") + e.what());
    return std::nullopt;
  }
  return autosave;
}

}  // namespace xmogen
