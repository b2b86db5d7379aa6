// Studio projects on disk: one JSON file (DESIGN §6), written atomically (core/atomic_file.h), so
// a save that fails or is killed leaves the previous file as it was.
//
//   {"format": "xmogen-project", "version": 1, "fps": 20, "next_take_id": 4, "selected_take": 3,
//    "mask": {"take": 3, "begin": 10, "end": 40} | null,
//    "takes": [{"id": 1, "name": "...", "origin": "generated", "sources": [], "prompt": "...",
//               "species": "tiger", "seed": 7, "guidance": 3.0, "steps": 10, "status": "new",
//               "track": 0, "start_frame": 0,
//               "motion": {"frames": 80, "encoding": "float32le-base64", "data": "..."}}],
//    "draft": {"prompt": "...", "species": "okapi", "frames": 80, "seed": 1, "guidance": 3.0,
//              "quality": "draft" | "final", "variants": 1, "bones": [24 metres] | null,
//              "bones_source": "Invent's bones", "invent_name": "okapi",
//              "preview": {"species": "okapi", "bones": [24 metres]} | null}}
//
// "draft" (the panels' state, core/studio_project.h ProjectDraft) is optional: files written
// before it existed load with none.
//
// Joint positions travel as little-endian float32 in base64: exact (a save and a load give the
// same bits) and a third of the size of JSON numbers. A file that is not such a project, or whose
// project breaks a rule of core/studio_project.h, is refused with an error that names the file and
// the field; nothing is changed on disk by a load.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "core/studio_project.h"

namespace xmogen {

constexpr int kProjectFormatVersion = 1;

class ProjectFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

nlohmann::json projectToJson(const Project& project);
// `source` names the file in errors ("FILE: takes[2].motion.data: ...").
Project projectFromJson(const nlohmann::json& j, const std::string& source);

// A JSON parse error's text (nlohmann's what()) with the file text it quotes ("last read:
// '...'", which in a truncated project is the whole cut-off base64 string, ~10 KB) cut to its
// first kQuotedJsonTextBytes bytes, between UTF-8 characters, and "... (N bytes, the first M
// shown)"; the line, column and what was expected stay. Other text comes back as it is.
constexpr size_t kQuotedJsonTextBytes = 60;
std::string shortenQuotedJsonText(const std::string& what);

// Refuses (ProjectFileError) a project that breaks a rule, before touching the file.
void saveProject(const std::filesystem::path& path, const Project& project);
Project loadProject(const std::filesystem::path& path);

}  // namespace xmogen
