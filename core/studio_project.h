// The studio's document (DESIGN §6): takes of generated or imported motion on tracks, the
// selection and the mask an edit regenerates. Plain data with value semantics, so a snapshot of
// the whole project is one copy (core/project_history.h keeps them for undo); the joint positions
// of a take are shared between snapshots, never copied, because a take's motion never changes
// after it is made (an edit makes a new take).
//
// Validity rules of a Project (validateProject checks them; the project file refuses a project
// that breaks one):
//  1. take ids are unique and >= 1, and next_take_id is 1 .. kMaxTakeId and greater than every
//     one;
//  2. every take has motion of >= 1 frame, finite, frames * 25 * 3 floats (metres, 20 fps);
//  3. a take's sources are ids of other takes in the project;
//  4. track >= 0 and start_frame >= 0 (where the take sits on the timeline, frames), steps >= 0,
//     guidance finite;
//  5. selected_take is 0 (none) or a take's id;
//  6. a mask names a take and 0 <= begin < end <= that take's frames (frames, end exclusive);
//  7. a draft has frames >= 0, variants 1 .. kMaxVariants, a finite guidance, and skeletons
//     for its bones (core/bones_file.h skeletonBonesProblem), its preview's with the preview's
//     species named;
//  8. every text (a take's name, prompt and species; the draft's) is valid UTF-8.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/motion_clip.h"
#include "core/skeleton.h"

namespace xmogen {

// The highest next_take_id a project may hold (rule 1), so take ids stop below it: more takes
// than a studio ever makes (one a second for 31 years), and far enough below INT_MAX that
// next_take_id never overflows. A file that holds more was not written by the studio.
constexpr int kMaxTakeId = 1000000000;

// The most variants one generate makes (the draft's `variants`, the Prompt panel's, the script's
// `variants K`, `xmogen generate --variants K`): the model samples them as one batch, and a
// batch of thousands takes minutes between the checkpoints where Cancel is seen.
constexpr int kMaxVariants = 64;

enum class TakeStatus { kNew, kAccepted, kRejected };
// "new", "accepted", "rejected".
const char* takeStatusName(TakeStatus status);
bool parseTakeStatus(std::string_view name, TakeStatus* status);

// How a take was made.
enum class TakeOrigin { kGenerated, kEdited, kTransition, kImported };
// "generated", "edited", "transition", "imported".
const char* takeOriginName(TakeOrigin origin);
bool parseTakeOrigin(std::string_view name, TakeOrigin* origin);

struct Take {
  int id = 0;
  std::string name;  // shown on the track ("tiger walk 2")
  TakeOrigin origin = TakeOrigin::kGenerated;
  std::vector<int> sources;  // edited: the take it edits; transition: the two it bridges
  // What made it (empty / 0 for an imported take).
  std::string prompt;
  std::string species;  // as asked: a table id or any WordNet animal name
  uint64_t seed = 0;
  double guidance = 0;
  int steps = 0;  // sampler iterations (the quality preset)
  TakeStatus status = TakeStatus::kNew;
  int track = 0;                             // timeline row
  int start_frame = 0;                       // where the take starts on the timeline
  std::shared_ptr<const MotionClip> motion;  // shared between snapshots; never null when valid

  int frames() const { return motion ? motion->frames : 0; }
};

struct Mask {
  int take = 0;   // id of the take the range is on
  int begin = 0;  // first frame of the range
  int end = 0;    // one past the last frame
};

// What the panels hold that is not a take yet: the Prompt panel's request and Invent's skeleton.
// Why it is in the file: an animator's typed prompt, or a skeleton tuned with Invent's sliders, is
// work too, and a crash or a reopened project must not lose it. It is not part of the undo
// history (typing a prompt is not an edit of the takes): the studio keeps it beside
// ProjectHistory and puts it into the Project only to write it.
struct ProjectDraft {
  std::string prompt;
  std::string species = "human_adult_man";
  int frames = 80;  // 0: the model's length estimator
  uint64_t seed = 1;
  double guidance = 3.0;
  bool final_quality = false;  // the quality preset: Draft (false) or Final
  int variants = 1;            // 1 .. kMaxVariants
  // The skeleton to generate on, and what it came from ("Invent's bones", "take 3's bones");
  // unset: the species' typical member.
  std::optional<BoneLengths> bones;
  std::string bones_source;
  std::string invent_name = "okapi";  // Invent's name field
  // Invent's preview as the user left it (rerolled, the sliders moved, a bones file loaded);
  // unset: none was shown.
  std::string preview_species;
  std::optional<BoneLengths> preview_bones;

  bool operator==(const ProjectDraft& o) const;
  bool operator!=(const ProjectDraft& o) const { return !(*this == o); }
};

struct Project {
  std::vector<Take> takes;  // in creation order
  int next_take_id = 1;
  int selected_take = 0;  // 0: none
  std::optional<Mask> mask;
  // The panels' draft, as the file holds it (unset in files written before it existed, and in
  // the studio's undo snapshots).
  std::optional<ProjectDraft> draft;

  const Take* find(int id) const;
  Take* find(int id);
  // Appends `take` with the next id (its own id is ignored) and returns that id. Throws
  // std::length_error, and changes nothing, when next_take_id has reached kMaxTakeId.
  int add(Take take);
};

// The first broken rule, as "rule N: what is wrong" naming the take; empty when valid.
std::string validateProject(const Project& project);

}  // namespace xmogen
