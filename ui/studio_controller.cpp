// StudioController: the document and its undo history, generation and export jobs, the panels'
// draft and Invent's preview. Saving, opening, the autosave and the project lock are in
// studio_controller_files.cpp.
#include "ui/studio_controller.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "core/bones_file.h"
#include "core/clip_export.h"
#include "core/png_writer.h"
#include "core/species_condition.h"
#include "core/species_table.h"
#include "core/utf8_text.h"
#include "render/clip_preview.h"
#include "render/offscreen_context.h"

namespace xmogen::ui {

namespace {

MotionClip subClip(const MotionClip& clip, FrameSpan range) {
  range.begin = std::clamp(range.begin, 0, clip.frames);
  range.end = std::clamp(range.end, range.begin, clip.frames);
  MotionClip out(range.end - range.begin);
  for (int t = range.begin; t < range.end; ++t) out.setFrame(t - range.begin, clip.frame(t));
  return out;
}

// A take's name: the prompt's first 28 characters, cut between characters (never inside one:
// the project file holds UTF-8 only).
std::string shortName(const std::string& prompt) {
  const std::string s = utf8Prefix(prompt, 28);
  return s.size() < prompt.size() ? s + "..." : s;
}

}  // namespace

BodyPlan inferPlan(const MotionClip& clip) {
  if (clip.frames == 0) return BodyPlan::kBiped;
  const double head = std::max(1e-3, clip.joint(0, kHead).y);
  const double wrists = std::min(clip.joint(0, kLeftWrist).y, clip.joint(0, kRightWrist).y);
  return wrists < 0.25 * head ? BodyPlan::kQuadruped : BodyPlan::kBiped;
}

StudioController::StudioController(std::unique_ptr<MotionService> service,
                                   std::filesystem::path project_path)
    : service_(std::move(service)),
      project_path_(std::move(project_path)),
      save_path_(project_path_) {
  std::string holder;
  lock_ = ProjectLock::acquire(project_path_, &holder);
  if (!lock_)
    lock_conflict_ =
        openElsewhere(project_path_, holder) + "; close it there first, or open a copy";
}

StudioController::~StudioController() = default;

BodyPlan StudioController::planOf(const Take& take) const {
  const auto it = plans_.find(take.id);
  if (it != plans_.end()) return it->second;
  const auto table = builtinSpecies().find(take.species);
  if (table) return table->plan;
  return take.motion ? inferPlan(*take.motion) : BodyPlan::kBiped;
}

void StudioController::say(std::string message) {
  messages_.push_back(std::move(message));
  message_is_error_.push_back(false);
  if (messages_.size() > 200) {
    messages_.erase(messages_.begin());
    message_is_error_.erase(message_is_error_.begin());
  }
}

void StudioController::sayError(std::string message) {
  say(std::move(message));
  message_is_error_.back() = true;
}

void StudioController::commit(std::string label, Project next) {
  history_.commit(std::move(label), std::move(next));
}

void StudioController::fitPlaybackToSelection() {
  const Take* take = selectedTake();
  const int frames = take ? std::max(1, take->frames()) : 1;
  const int keep = playback.frame();
  playback.setRange(0, frames, kFps);
  playback.seekFrame(std::min(keep, frames - 1));
  timeline.frameRange(0, frames);
}

void StudioController::selectTake(int id) {
  if (project().selected_take == id || (id != 0 && !project().find(id))) return;
  Project next = project();
  next.selected_take = id;
  commit("select take", std::move(next));
  fitPlaybackToSelection();
}

void StudioController::setStatus(int id, TakeStatus status) {
  Project next = project();
  Take* take = next.find(id);
  if (!take || take->status == status) return;
  take->status = status;
  commit(std::string(takeStatusName(status)) + " " + take->name, std::move(next));
}

bool StudioController::deleteTake(int id) {
  const Take* take = project().find(id);
  if (!take) {
    sayError("delete: take " + std::to_string(id) + " is not a take of the project");
    return false;
  }
  if (const std::string job = takeJobPending(); !job.empty()) {
    sayError("delete: a " + job + " job is running; wait for it or cancel it first");
    return false;
  }
  const std::string name = take->name;
  Project next = project();
  const auto at =
      std::find_if(next.takes.begin(), next.takes.end(), [&](const Take& t) { return t.id == id; });
  const size_t index = static_cast<size_t>(at - next.takes.begin());
  next.takes.erase(at);
  for (Take& t : next.takes)
    t.sources.erase(std::remove(t.sources.begin(), t.sources.end(), id), t.sources.end());
  if (next.mask && next.mask->take == id) next.mask.reset();
  if (next.selected_take == id)
    next.selected_take =
        next.takes.empty() ? 0 : next.takes[std::min(index, next.takes.size() - 1)].id;
  commit("delete " + name, std::move(next));
  fitPlaybackToSelection();
  return true;
}

bool StudioController::renameTake(int id, const std::string& name) {
  if (!project().find(id)) {
    sayError("rename: take " + std::to_string(id) + " is not a take of the project");
    return false;
  }
  if (name.find_first_not_of(" \t\n") == std::string::npos) {
    sayError("rename: type a name first");
    return false;
  }
  Project next = project();
  Take* take = next.find(id);
  if (take->name == name) return true;
  take->name = name;
  if (const std::string why = validateProject(next); !why.empty()) {
    sayError("rename: not renamed: " + why);
    return false;
  }
  commit("rename take " + std::to_string(id), std::move(next));
  return true;
}

void StudioController::setMask(int take_id, FrameSpan range) {
  const Take* take = project().find(take_id);
  if (!take) return;
  if (range.empty()) return clearMask();
  range.begin = std::clamp(range.begin, 0, take->frames());
  range.end = std::clamp(range.end, range.begin, take->frames());
  if (range.empty()) return clearMask();
  Project next = project();
  next.mask = Mask{take_id, range.begin, range.end};
  commit("mask frames " + std::to_string(range.begin) + "-" + std::to_string(range.end),
         std::move(next));
}

void StudioController::clearMask() {
  if (!project().mask) return;
  Project next = project();
  next.mask.reset();
  commit("clear mask", std::move(next));
}

std::string StudioController::takeJobPending() const {
  for (const char* job : {"generate", "regenerate", "transition"})
    if (jobs_.holds(job)) return job;
  return "";
}

bool StudioController::undo() {
  // A job's takes are committed on top of the state it finds: after an undo that drops the
  // redo step, which the user never asked to lose. So undo and redo wait for the job.
  if (const std::string job = takeJobPending(); !job.empty()) {
    sayError("undo: a " + job + " job is running; wait for it or cancel it first");
    return false;
  }
  const bool done = history_.undo();
  if (done) fitPlaybackToSelection();
  return done;
}

bool StudioController::redo() {
  if (const std::string job = takeJobPending(); !job.empty()) {
    sayError("redo: a " + job + " job is running; wait for it or cancel it first");
    return false;
  }
  const bool done = history_.redo();
  if (done) fitPlaybackToSelection();
  return done;
}

void StudioController::addMotions(const std::string& label, std::vector<Take> takes,
                                  const std::vector<BodyPlan>& plans, uint64_t epoch) {
  const std::string job = label.substr(0, label.find(' '));
  if (!sameDocument(epoch))
    return sayError(job + ": its result belongs to the project open when it started; not added");
  Project next = project();
  // Each generation goes on a new track below the others, so takes never overlap; ids are never
  // reused (an undo takes next_take_id back), so a source id always means the take it meant.
  int track = 0;
  for (const Take& t : next.takes) track = std::max(track, t.track + 1);
  next.next_take_id = std::max(next.next_take_id, highest_take_id_ + 1);
  int first = 0, added = 0;
  for (size_t k = 0; k < takes.size(); ++k) {
    Take& take = takes[k];
    bool finite = take.motion && take.motion->frames > 0;
    for (size_t i = 0; finite && i < take.motion->xyz.size(); ++i)
      finite = std::isfinite(take.motion->xyz[i]);
    if (!finite) {
      sayError(job + ": the model gave a motion with no frames or non-finite positions; not added");
      continue;
    }
    // A source undone or deleted while the job ran is no longer there to point at (rule 3).
    const size_t before = take.sources.size();
    take.sources.erase(std::remove_if(take.sources.begin(), take.sources.end(),
                                      [&](int id) { return !next.find(id); }),
                       take.sources.end());
    if (take.sources.size() != before)
      sayError(job +
               ": a take it was made from is gone (undone); the new take keeps no link to it");
    take.track = track + added;
    const int id = next.add(std::move(take));
    highest_take_id_ = std::max(highest_take_id_, id);
    plans_[id] = plans[k];
    if (!first) first = id;
    ++added;
  }
  if (!added) return;
  next.selected_take = first;
  commit(label, std::move(next));
  fitPlaybackToSelection();
  playback.seekFrame(0);
  autosaveNow();  // every generation is autosaved
}

void StudioController::generate(const GenerateRequest& request) {
  if (!service_) return sayError("generate: no model is loaded (start with --model DIR)");
  if (request.prompt.find_first_not_of(" \t\n") == std::string::npos)
    return sayError("generate: type a prompt first");
  const GenerateRequest r = request;
  const uint64_t epoch = document_epoch_;
  jobs_.submit("generate", [this, r, epoch](JobContext& job) -> std::function<void()> {
    job.total = service_->iterations(r.quality);
    const Species* table = builtinSpecies().find(r.species);
    // However the job ends (done, cancelled, an error), the live preview goes with it.
    struct ClearLive {
      StudioController* c;
      ~ClearLive() {
        std::lock_guard<std::mutex> lock(c->live_mutex_);
        c->live_ = {};
      }
    } clear_live{this};
    auto motions = service_->generate(
        r,
        [&](int done, int total) {
          job.done = done;
          job.total = total;
        },
        &job.cancel,
        [&](int done, int total, const MotionClip& partial) {
          std::lock_guard<std::mutex> lock(live_mutex_);
          live_.clip = std::make_shared<const MotionClip>(partial);
          live_.plan = table ? table->plan : inferPlan(partial);
          live_.iteration = done;
          live_.iterations = total;
        });
    const int steps = service_->iterations(r.quality);
    return [this, r, motions = std::move(motions), steps, epoch] {
      std::vector<Take> takes;
      std::vector<BodyPlan> plans;
      for (const ServiceMotion& m : motions) {
        if (m.cancelled) continue;
        Take t;
        t.name = shortName(r.prompt) + (motions.size() > 1 ? " #" + std::to_string(m.seed) : "");
        t.origin = TakeOrigin::kGenerated;
        t.prompt = r.prompt;
        t.species = r.species;
        t.seed = m.seed;
        t.guidance = r.guidance;
        t.steps = steps;
        t.motion = std::make_shared<const MotionClip>(m.clip);
        takes.push_back(std::move(t));
        plans.push_back(m.plan);
      }
      if (takes.empty()) return sayError("generate: cancelled");
      addMotions("generate \"" + shortName(r.prompt) + "\"", std::move(takes), plans, epoch);
      say("generated " + std::to_string(plans.size()) + " take(s) of " + r.species);
    };
  });
}

QualityPreset StudioController::presetOf(const Take& take, const MotionService* service) {
  return service && take.steps > service->iterations(QualityPreset::kDraft) ? QualityPreset::kFinal
                                                                            : QualityPreset::kDraft;
}

void StudioController::regenerateMask(const std::string& prompt, uint64_t seed,
                                      QualityPreset quality) {
  if (!service_) return sayError("regenerate: no model is loaded");
  if (!project().mask) return sayError("regenerate: drag on the timeline to mask a range first");
  const Mask mask = *project().mask;
  const Take* source = project().find(mask.take);
  if (!source) return sayError("regenerate: the masked take is gone");
  const Take base = *source;
  const BodyPlan plan = planOf(base);
  const uint64_t epoch = document_epoch_;
  jobs_.submit("regenerate", [=](JobContext&) -> std::function<void()> {
    ServiceMotion m = service_->regenerate(*base.motion, base.species,
                                           FrameSpan{mask.begin, mask.end}, prompt, seed, quality);
    return [this, base, m = std::move(m), prompt, seed, plan, quality, epoch] {
      Take t;
      t.name = base.name + " (edit)";
      t.origin = TakeOrigin::kEdited;
      t.sources = {base.id};
      t.prompt = prompt;
      t.species = base.species;
      t.seed = seed;
      t.guidance = service_->defaultGuidance();  // what regenerate samples with
      t.steps = service_->iterations(quality);
      t.motion = std::make_shared<const MotionClip>(m.clip);
      addMotions("regenerate frames", {std::move(t)}, {plan}, epoch);
    };
  });
}

void StudioController::transition(int take_a, int take_b, int bridge_frames,
                                  const std::string& prompt, uint64_t seed, QualityPreset quality) {
  if (!service_) return sayError("transition: no model is loaded");
  const Take* a = project().find(take_a);
  const Take* b = project().find(take_b);
  if (!a || !b || take_a == take_b) return sayError("transition: select two different takes");
  const Take ta = *a, tb = *b;
  const uint64_t epoch = document_epoch_;
  jobs_.submit("transition", [=](JobContext&) -> std::function<void()> {
    ServiceMotion m = service_->transition(*ta.motion, ta.species, *tb.motion, tb.species,
                                           bridge_frames, prompt, seed, quality);
    return [this, ta, tb, m = std::move(m), prompt, seed, quality, epoch] {
      Take t;
      t.name = ta.name + " -> " + tb.name;
      t.origin = TakeOrigin::kTransition;
      t.sources = {ta.id, tb.id};
      t.prompt = prompt;
      t.species = ta.species;
      t.seed = seed;
      t.guidance = service_->defaultGuidance();  // what transition samples with
      t.steps = service_->iterations(quality);
      t.motion = std::make_shared<const MotionClip>(m.clip);
      addMotions("transition", {std::move(t)}, {m.plan}, epoch);
    };
  });
}

void StudioController::previewSpecies(const std::string& name, uint64_t seed, double temperature) {
  if (!service_) {
    species_preview_error_ = "no model is loaded: Invent needs the CGAE";
    return;
  }
  jobs_.submit("species preview", [=](JobContext&) -> std::function<void()> {
    try {
      SkeletonPreview p = service_->skeleton(name, seed, temperature);
      return [this, p = std::move(p)] {
        species_preview_ = p;
        species_preview_error_.clear();
        notePreview();
      };
    } catch (const UnknownSpeciesName& e) {
      const std::string why = e.what();
      return [this, why] {
        // A typo does not throw away the skeleton shown (rerolled, tuned with the sliders).
        species_preview_error_ = why;
      };
    }
  });
}

bool StudioController::scalePreviewBone(int bone, double scale) {
  return scalePreviewBones({bone}, scale);
}

bool StudioController::scalePreviewBones(const std::vector<int>& group, double scale) {
  if (!species_preview_ || !(scale > 0)) return false;
  BoneLengths bones = species_preview_->bones;
  for (int bone : group) {
    if (bone < 0 || bone >= kNumBones) return false;
    bones[bone] *= scale;
  }
  // All of the group or none of it: a group half scaled would no longer match its slider.
  if (const std::string why = skeletonBonesProblem(bones, "preview bones"); !why.empty()) {
    sayError("Invent: not scaled: " + why);  // the preview keeps its lengths
    return false;
  }
  species_preview_->bones = bones;
  species_preview_->pose = restPose(species_preview_->plan, species_preview_->bones);
  notePreview();
  return true;
}

void StudioController::notePreview() {
  ProjectDraft next = draft_;
  next.preview_species = species_preview_ ? species_preview_->species : "";
  if (species_preview_)
    next.preview_bones = species_preview_->bones;
  else
    next.preview_bones.reset();
  changeDraft(next);
}

void StudioController::changeDraft(const ProjectDraft& next) {
  if (next == draft_) return;
  draft_ = next;
  ++draft_revision_;
}

void StudioController::setRequestDraft(const ProjectDraft& fields) {
  ProjectDraft next = fields;
  next.preview_species = draft_.preview_species;
  next.preview_bones = draft_.preview_bones;
  // A draft the project file refuses (rule 7: a NaN guidance, bones outside 0.001-20 m) would
  // stop every save and autosave of the takes with it. The field at fault keeps the value it
  // had (said once per reason); the other fields, a prompt typed since, are kept as usual.
  // The panels send their fields every frame; an unchanged draft (valid: it got here, or came
  // from a file that loaded) is not checked again.
  const auto problem = [](const ProjectDraft& d) {
    Project probe;
    probe.draft = d;
    return validateProject(probe);
  };
  if (next == draft_) {
    draft_refusal_.clear();
  } else if (const std::string why = problem(next); !why.empty()) {
    if (why != draft_refusal_) sayError("prompt: not kept in the project: " + why);
    draft_refusal_ = why;
    ProjectDraft kept = next;
    if (!std::isfinite(kept.guidance)) kept.guidance = draft_.guidance;
    if (kept.frames < 0) kept.frames = draft_.frames;
    if (kept.variants < 1 || kept.variants > kMaxVariants) kept.variants = draft_.variants;
    if (kept.bones && !skeletonBonesProblem(*kept.bones).empty()) {
      kept.bones = draft_.bones;
      kept.bones_source = draft_.bones_source;
    }
    if (!problem(kept).empty()) return;  // nothing of it is kept
    next = kept;
  } else {
    draft_refusal_.clear();
  }
  changeDraft(next);
  if (adopt_next_draft_) draft_saved_revision_ = draft_revision_;
  adopt_next_draft_ = false;
}

Project StudioController::snapshot() const {
  Project p = project();
  p.draft = draft_;
  return p;
}

void StudioController::takeDraftFrom(Project& loaded, bool saved) {
  std::optional<ProjectDraft> d = std::move(loaded.draft);
  loaded.draft.reset();  // the history's snapshots hold no draft (it is not undoable)
  if (!d) {
    // An older file: it holds what the panels show now.
    adopt_next_draft_ = true;
    draft_saved_revision_ = draft_revision_;
    return;
  }
  adopt_next_draft_ = false;
  draft_ = *d;
  ++draft_revision_;
  if (saved) draft_saved_revision_ = draft_revision_;
  ++draft_epoch_;
  species_preview_.reset();
  species_preview_error_.clear();
  if (draft_.preview_bones && service_)
    showPreviewOn(draft_.preview_species, *draft_.preview_bones, "", "Invent's preview");
}

bool StudioController::savePreviewBones(const std::filesystem::path& path) {
  if (!species_preview_) {
    sayError("save bones: Invent a species first");
    return false;
  }
  try {
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    writeBonesFile(path, species_preview_->species, species_preview_->bones);
  } catch (const std::exception& e) {
    sayError(std::string("save bones: ") + e.what());
    return false;
  }
  say("saved the bones of " + species_preview_->species + " to " + path.string());
  return true;
}

std::string StudioController::loadPreviewBones(const std::filesystem::path& path) {
  SkeletonFile file;
  try {
    file = readSkeletonFile(path);
  } catch (const std::exception& e) {
    species_preview_error_ = e.what();
    sayError(std::string("load bones: ") + e.what());
    return "";
  }
  const std::string species = !file.species.empty() ? file.species
                              : species_preview_    ? species_preview_->species
                                                    : "";
  if (species.empty()) {
    species_preview_error_ = path.string() +
                             ": the file names no species (field 'species'); Invent one first "
                             "to load these bones onto it";
    sayError("load bones: " + species_preview_error_);
    return "";
  }
  const std::string loaded = "loaded the bones of " + path.string() + " onto " + species;
  if (species_preview_ && species_preview_->species == species) {
    species_preview_->bones = file.bones;
    species_preview_->pose = restPose(species_preview_->plan, file.bones);
    species_preview_error_.clear();
    notePreview();
    say(loaded);
    return species;
  }
  if (!service_) {
    species_preview_error_ = "no model is loaded: Invent needs the CGAE";
    return "";
  }
  showPreviewOn(species, file.bones, loaded, "load bones: " + path.string() + ": field 'species'");
  return species;
}

void StudioController::showPreviewOn(const std::string& species, const BoneLengths& bones,
                                     std::string said, std::string what) {
  // The species' body plan and name resolution come from the CGAE; the lengths are the given.
  jobs_.submit("species preview", [=](JobContext&) -> std::function<void()> {
    try {
      SkeletonPreview p = service_->skeleton(species, 0, 0);
      p.bones = bones;
      p.pose = restPose(p.plan, bones);
      return [this, p = std::move(p), said] {
        species_preview_ = p;
        species_preview_error_.clear();
        notePreview();
        if (!said.empty()) say(said);
      };
    } catch (const UnknownSpeciesName& e) {
      const std::string why = what + ": " + e.what();
      return [this, why] {
        species_preview_error_ = why;  // the preview shown stays
        sayError(why);
      };
    }
  });
}

void StudioController::exportTake(int take_id, const std::filesystem::path& path, double fps,
                                  std::optional<FrameSpan> range, bool bone_mesh) {
  const Take* take = project().find(take_id);
  if (!take) return sayError("export: select a take first");
  const MotionClip clip = range ? subClip(*take->motion, *range) : *take->motion;
  const BodyPlan plan = planOf(*take);
  const int playhead =
      std::clamp(playback.frame() - (range ? range->begin : 0), 0, std::max(0, clip.frames - 1));
  const std::string name = take->name;
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  // Checked here, with the studio's own list: the exporters' message leaves out .png, which only
  // the studio writes (a frame of the viewport).
  if (ext != ".glb" && ext != ".bvh" && ext != ".npy" && ext != ".gif" && ext != ".png")
    return sayError("export: " + path.string() +
                    ": expected a file name ending in .glb, .bvh, .npy, .gif or .png");
  jobs_.submit("export", [=](JobContext&) -> std::function<void()> {
    // The Export panel's default (out/take.glb) names a folder that a fresh checkout lacks.
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    // GL previews need a context of the job thread's own: one kept for the thread's life
    // (render/offscreen_context.h, ofThisThread), not one made and destroyed per export while
    // the UI thread draws.
    render::OffscreenContext* context = nullptr;
    if (ext == ".gif" || ext == ".png") context = &render::OffscreenContext::ofThisThread();
    if (ext == ".png") {
      render::ClipPreview preview(*context, clip, plan, kFps);
      writePng(path, preview.renderFrame(playhead));
    } else {
      ClipExportOptions o;
      o.fps = fps;
      o.take_name = name;
      o.gltf_bone_mesh = bone_mesh;
      if (context)
        o.gif_preview = [&](const MotionClip& c, BodyPlan p, double f) {
          return render::renderClipGif(*context, c, p, f);
        };
      exportClip(path, plan, clip, kFps, o);
    }
    return [this, path] { say("exported " + path.string()); };
  });
}

StudioController::LivePreview StudioController::livePreview() const {
  std::lock_guard<std::mutex> lock(live_mutex_);
  return live_;
}

void StudioController::waitForJobs() {
  jobs_.waitIdle();
  tick(0);
  flushWrites();  // the autosaves of the takes just added
}

void StudioController::tick(double dt_s) {
  playback.update(dt_s);
  applyWrites();
  for (std::string& e : jobs_.poll()) sayError(std::move(e));
  since_autosave_s_ += dt_s;
  if (since_autosave_s_ >= autosaveInterval()) autosaveNow();
}

}  // namespace xmogen::ui
