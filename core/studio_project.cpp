#include "core/studio_project.h"

#include <cmath>
#include <set>
#include <stdexcept>
#include <utility>

#include "core/bones_file.h"
#include "core/utf8_text.h"

namespace xmogen {

const char* takeStatusName(TakeStatus status) {
  switch (status) {
    case TakeStatus::kNew:
      return "new";
    case TakeStatus::kAccepted:
      return "accepted";
    case TakeStatus::kRejected:
      return "rejected";
  }
  return "?";
}

bool parseTakeStatus(std::string_view name, TakeStatus* status) {
  for (TakeStatus s : {TakeStatus::kNew, TakeStatus::kAccepted, TakeStatus::kRejected})
    if (name == takeStatusName(s)) {
      *status = s;
      return true;
    }
  return false;
}

const char* takeOriginName(TakeOrigin origin) {
  switch (origin) {
    case TakeOrigin::kGenerated:
      return "generated";
    case TakeOrigin::kEdited:
      return "edited";
    case TakeOrigin::kTransition:
      return "transition";
    case TakeOrigin::kImported:
      return "imported";
  }
  return "?";
}

bool parseTakeOrigin(std::string_view name, TakeOrigin* origin) {
  for (TakeOrigin o : {TakeOrigin::kGenerated, TakeOrigin::kEdited, TakeOrigin::kTransition,
                       TakeOrigin::kImported})
    if (name == takeOriginName(o)) {
      *origin = o;
      return true;
    }
  return false;
}

const Take* Project::find(int id) const {
  for (const Take& t : takes)
    if (t.id == id) return &t;
  return nullptr;
}

Take* Project::find(int id) {
  for (Take& t : takes)
    if (t.id == id) return &t;
  return nullptr;
}

int Project::add(Take take) {
  if (next_take_id >= kMaxTakeId)
    throw std::length_error("the project has used every take id (the last is " +
                            std::to_string(kMaxTakeId - 1) +
                            "); save it and start a new project to add more");
  take.id = next_take_id++;
  takes.push_back(std::move(take));
  return takes.back().id;
}

bool ProjectDraft::operator==(const ProjectDraft& o) const {
  return prompt == o.prompt && species == o.species && frames == o.frames && seed == o.seed &&
         guidance == o.guidance && final_quality == o.final_quality && variants == o.variants &&
         bones == o.bones && bones_source == o.bones_source && invent_name == o.invent_name &&
         preview_species == o.preview_species && preview_bones == o.preview_bones;
}

namespace {

// The first text field that is not valid UTF-8, named, with the offset of its first bad byte.
std::string textProblem(const Project& project) {
  const auto bad = [](const std::string& where, const std::string& text) -> std::string {
    const size_t at = invalidUtf8Offset(text);
    if (at == std::string::npos) return "";
    return where + " is not valid UTF-8 (byte " + std::to_string(at) + ")";
  };
  for (const Take& t : project.takes) {
    const std::string which = "take " + std::to_string(t.id) + ": ";
    for (const auto& [field, text] : {std::pair<const char*, const std::string&>{"name", t.name},
                                      {"prompt", t.prompt},
                                      {"species", t.species}})
      if (std::string why = bad(which + field, text); !why.empty()) return why;
  }
  if (project.draft) {
    const ProjectDraft& d = *project.draft;
    for (const auto& [field, text] :
         {std::pair<const char*, const std::string&>{"prompt", d.prompt},
          {"species", d.species},
          {"bones_source", d.bones_source},
          {"invent_name", d.invent_name},
          {"preview_species", d.preview_species}})
      if (std::string why = bad(std::string("draft.") + field, text); !why.empty()) return why;
  }
  return "";
}

}  // namespace

std::string validateProject(const Project& project) {
  if (project.next_take_id < 1 || project.next_take_id > kMaxTakeId)
    return "rule 1: next_take_id " + std::to_string(project.next_take_id) + " must be 1 .. " +
           std::to_string(kMaxTakeId);
  std::set<int> ids;
  for (const Take& t : project.takes) {
    const std::string which = "take " + std::to_string(t.id);
    if (t.id < 1 || !ids.insert(t.id).second)
      return "rule 1: " + which + ": ids must be unique and >= 1";
    if (t.id >= project.next_take_id)
      return "rule 1: " + which + ": next_take_id " + std::to_string(project.next_take_id) +
             " must be greater than every take id";
    if (!t.motion || t.motion->frames < 1)
      return "rule 2: " + which + ": expected motion of at least 1 frame";
    const size_t expected = static_cast<size_t>(t.motion->frames) * kNumJoints * 3;
    if (t.motion->xyz.size() != expected)
      return "rule 2: " + which + ": expected " + std::to_string(expected) + " floats for " +
             std::to_string(t.motion->frames) + " frames, got " +
             std::to_string(t.motion->xyz.size());
    for (float v : t.motion->xyz)
      if (!std::isfinite(v)) return "rule 2: " + which + ": joint positions must be finite";
    if (t.track < 0 || t.start_frame < 0)
      return "rule 4: " + which + ": track and start_frame must be >= 0";
    if (t.steps < 0 || !std::isfinite(t.guidance))
      return "rule 4: " + which + ": steps must be >= 0 and guidance finite";
  }
  for (const Take& t : project.takes)
    for (int s : t.sources)
      if (s == t.id || !ids.count(s))
        return "rule 3: take " + std::to_string(t.id) + ": source " + std::to_string(s) +
               " is not another take of the project";
  if (project.selected_take != 0 && !ids.count(project.selected_take))
    return "rule 5: selected_take " + std::to_string(project.selected_take) + " is not a take";
  if (project.draft) {
    const ProjectDraft& d = *project.draft;
    if (d.frames < 0 || d.variants < 1 || !std::isfinite(d.guidance))
      return "rule 7: draft: frames must be >= 0, variants >= 1 and guidance finite";
    if (d.variants > kMaxVariants)
      return "rule 7: draft: variants " + std::to_string(d.variants) + " is above " +
             std::to_string(kMaxVariants) + ", the most one generate makes";
    if (d.bones)
      if (const std::string why = skeletonBonesProblem(*d.bones, "draft.bones"); !why.empty())
        return "rule 7: " + why;
    if (d.preview_bones) {
      if (const std::string why = skeletonBonesProblem(*d.preview_bones, "draft.preview_bones");
          !why.empty())
        return "rule 7: " + why;
      if (d.preview_species.empty())
        return "rule 7: draft: preview_bones need the preview's species (preview_species)";
    }
  }
  if (const std::string why = textProblem(project); !why.empty()) return "rule 8: " + why;
  if (project.mask) {
    const Mask& m = *project.mask;
    const Take* t = project.find(m.take);
    if (!t) return "rule 6: the mask's take " + std::to_string(m.take) + " is not a take";
    if (m.begin < 0 || m.begin >= m.end || m.end > t->frames())
      return "rule 6: mask [" + std::to_string(m.begin) + ", " + std::to_string(m.end) +
             ") must satisfy 0 <= begin < end <= " + std::to_string(t->frames()) + " (take " +
             std::to_string(m.take) + "'s frames)";
  }
  return "";
}

}  // namespace xmogen
