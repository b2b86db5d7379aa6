// StudioController's files: save and Save As, open, the autosave and crash recovery, and the
// lock that keeps one studio per project (DESIGN §6: a user's work is never lost). The document,
// jobs and panels' state are in studio_controller.cpp.
#include "ui/studio_controller.h"

#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "core/file_names.h"
#include "core/project_autosave.h"
#include "core/project_file.h"
#include "core/project_lock.h"

namespace xmogen::ui {

namespace {

// Also for files not written yet (a new project: equivalent() needs both to exist), and
// through symbolic links: "./new.json" and its absolute path are one file.
bool isSameFile(const std::filesystem::path& a, const std::filesystem::path& b) {
  if (a == b) return true;
  std::error_code ec;
  if (std::filesystem::equivalent(a, b, ec)) return true;
  std::error_code ea, eb;
  const std::filesystem::path ca = std::filesystem::weakly_canonical(a, ea);
  const std::filesystem::path cb = std::filesystem::weakly_canonical(b, eb);
  return !ea && !eb && ca == cb;
}

bool isLockOf(const std::optional<ProjectLock>& lock, const std::filesystem::path& path) {
  return lock && isSameFile(lock->project(), path);
}

}  // namespace

std::optional<ProjectLock> StudioController::lockFor(const std::filesystem::path& path,
                                                     const std::string& verb, bool* refused) {
  *refused = false;
  if (isLockOf(lock_, path)) return std::nullopt;  // held already, as the open project's
  if (isLockOf(save_as_lock_, path)) return std::exchange(save_as_lock_, std::nullopt);
  std::string holder;
  std::optional<ProjectLock> lock = ProjectLock::acquire(path, &holder);
  if (!lock) {
    *refused = true;
    sayError(verb + ": " + openElsewhere(path, holder) +
             "; close it there first, or choose another file");
  }
  return lock;
}

// Ctrl+S right after a Save As goes where the Save As went, even before its result is back.
void StudioController::save() { saveAs(save_path_); }

bool StudioController::replacesOtherFile(const std::filesystem::path& path) const {
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec))) return false;
  for (const std::filesystem::path& own : {project_path_, save_path_}) {
    if (path == own) return false;
    if (std::filesystem::equivalent(path, own, ec) && !ec) return false;
  }
  return true;
}

void StudioController::saveAs(const std::filesystem::path& path, bool replace_other) {
  // First: a studio without its project's lock must not even keep aside the autosave beside
  // that file, which is the other studio's live one. Another name it may save to.
  if (!lock_ && isSameFile(path, project_path_))
    return sayError("save: not saved: " + lock_conflict_ + "; Save As another name");
  if (!replace_other && replacesOtherFile(path))
    return sayError("save: not saved: " + path.string() +
                    " exists and is not this project; choose Replace to write over it, or "
                    "another name");
  // The writer removes the autosave beside `path` and, saving elsewhere, the one beside the
  // current path, once the file is written (rule 2 of ui/project_writer.h): neither may be one
  // an earlier session left for recovery that nobody answered for. One that cannot be kept
  // aside (a folder that lets this user write files but not move another's) stays where it is:
  // the save goes ahead without removing it, since refusing would leave the work of this
  // session nowhere at all.
  const bool own_free = lock_ && keepUnansweredAutosave(project_path_);
  if (lock_ && !own_free)
    say("save: the autosave an earlier session left, " + autosavePathFor(project_path_).string() +
        ", stays where it is (it could not be kept aside, said above)");
  if (!isLockOf(lock_, path)) {
    bool refused = false;
    std::optional<ProjectLock> lock = lockFor(path, "save", &refused);
    if (refused) return;
    save_as_lock_ = std::move(lock);  // the open project's once the save lands (applyWrites)
  }
  std::vector<std::filesystem::path> discard;
  bool keep_target_autosave = isSameFile(path, project_path_) && !own_free;
  if (!isSameFile(path, project_path_)) {
    if (own_free) discard.push_back(project_path_);
    // This session's writer writes no autosave beside `path` (only beside projectPath()), so
    // what is there is another session's: no need to wait for the writes on their way.
    if (const auto other = unansweredAutosave(path); other && !keepAside(*other))
      stuck_autosaves_.insert(*other);
    keep_target_autosave = isStuck(path);
  }
  save_path_ = path;
  writer_.save(path, snapshot(), stamp(), std::move(discard), keep_target_autosave);
}

bool StudioController::isStuck(const std::filesystem::path& project) const {
  const std::filesystem::path autosave = autosavePathFor(project);
  for (const std::filesystem::path& stuck : stuck_autosaves_)
    if (isSameFile(stuck, autosave)) return true;
  return false;
}

void StudioController::dropStaleSaveAsLock(const ProjectWriter::Result& r) {
  // The lock a Save As took for a file it no longer goes to (a later Save As or Ctrl+S went
  // elsewhere): let go once that file's own write is back, so no other studio is refused it.
  if (r.kind == ProjectWriter::Kind::kSave && isLockOf(save_as_lock_, r.project) &&
      !isSameFile(r.project, save_path_) && !isSameFile(r.project, project_path_))
    save_as_lock_.reset();
}

void StudioController::flushWrites() {
  // Applying a save elsewhere can queue more (see applyWrites): until nothing is left.
  do {
    writer_.waitIdle();
    applyWrites();
  } while (writer_.busy());
}

void StudioController::applyWrites() {
  for (ProjectWriter::Result& r : writer_.poll()) {
    const bool autosave = r.kind == ProjectWriter::Kind::kAutosave;
    const bool current = r.stamp.document == history_epoch_;
    if (autosave && current && r.project == project_path_) last_autosave_failed_ = !r.error.empty();
    if (!r.error.empty()) {
      sayError((autosave ? "autosave: " : "save: ") + r.error);  // a failed save leaves it dirty
      // A failed Save As: Ctrl+S saves where the project lives again.
      if (!autosave && current && r.project == save_path_) save_path_ = project_path_;
      dropStaleSaveAsLock(r);
      continue;
    }
    if (autosave) continue;
    // A save of a project closed since (open()) changes nothing of the open one; nor does an
    // earlier save to a path a later Save As has left.
    if (current && (r.project == save_path_ || r.project == project_path_)) {
      history_.markSaved(r.stamp.revision);
      draft_saved_revision_ = r.stamp.draft;
      since_autosave_s_ = 0;
      if (r.project == save_path_ && r.project != project_path_) {
        const std::filesystem::path old = project_path_;
        const bool held_old = static_cast<bool>(lock_);  // else its autosave is another studio's
        project_path_ = r.project;
        // The old file's lock goes with it (its autosave is removed just below).
        if (isLockOf(save_as_lock_, r.project)) lock_ = std::exchange(save_as_lock_, std::nullopt);
        // Edits made while the save was on its way are autosaved where the project now lives,
        // and only then is the old path's autosave (which may hold them) removed again: an
        // autosave of it asked for meanwhile may have landed after the save removed it.
        if (unsaved()) autosaveNow();
        if (held_old && !isStuck(old)) writer_.discardAutosave(old);
      }
    }
    dropStaleSaveAsLock(r);
    say("saved " + r.project.string());
  }
}

void StudioController::open(const std::filesystem::path& path) {
  if (jobs_.busy())
    return sayError("open: a " + jobs_.currentLabel() +
                    " job is running; wait for it or cancel it");
  // A save still on its way may be of the very file being opened: read it once written.
  flushWrites();
  bool refused = false;
  std::optional<ProjectLock> lock = lockFor(path, "open", &refused);
  if (refused) return;  // the open project stays as it was
  Project loaded;
  try {
    loaded = loadProject(path);
  } catch (const std::exception& e) {
    return sayError(std::string("open: ") + e.what());  // the open project stays as it was
  }
  // Unsaved work of the project being closed goes to its autosave first, and is not closed
  // unless it got there: nothing is lost.
  if (unsaved()) {
    last_autosave_failed_ = false;
    autosaveNow();
    flushWrites();
    if (last_autosave_failed_)
      return sayError("open: " + path.string() + " not opened: the unsaved changes of " +
                      project_path_.string() +
                      " could not be autosaved (said above); save them elsewhere first");
  }
  if (lock) lock_ = std::move(lock);  // the closed project's lock goes (nullopt: it was this one)
  lock_conflict_.clear();
  takeDraftFrom(loaded, /*saved=*/true);
  history_ = ProjectHistory(std::move(loaded));
  history_.markSaved();
  plans_.clear();
  ++document_epoch_;
  ++history_epoch_;  // results of writes still on their way belong to the closed project
  highest_take_id_ = 0;
  project_path_ = save_path_ = path;
  recovery_answered_ = false;
  fitPlaybackToSelection();
  say("opened " + path.string());
}

std::optional<std::filesystem::path> StudioController::recoveryOffer(std::string* why) const {
  return recoveryFor(project_path_, why);
}

void StudioController::recover(const std::filesystem::path& autosave) {
  recovery_answered_ = true;
  try {
    // An edit on top of the file's state: dirty (not saved yet), and Undo goes back to the file.
    Project recovered = loadProject(autosave);
    takeDraftFrom(recovered, /*saved=*/false);
    commit("recover autosave", std::move(recovered));
    plans_.clear();
    ++document_epoch_;
    fitPlaybackToSelection();
    say("recovered " + autosave.string() + " (save to keep it)");
  } catch (const std::exception& e) {
    sayError(std::string("recover: ") + e.what());
  }
}

void StudioController::declineRecovery(const std::filesystem::path& autosave) {
  writer_.waitIdle();  // no autosave of this session half-way to the file being moved (rare)
  // Answered once it is out of the way; a failed rename leaves it to be asked for again before
  // any write that would replace it.
  recovery_answered_ = keepAside(autosave);
}

bool StudioController::keepAside(const std::filesystem::path& autosave) {
  // The suffix is added so that the name still fits (core/file_names.h): an autosave of a
  // project with a long name could otherwise never be kept aside, and every save would refuse.
  const std::string name = autosave.filename().string();
  std::filesystem::path kept = autosave.parent_path() / fileNameWithSuffix(name, ".declined");
  std::error_code ec;
  // One kept by an earlier session stays: the first free name, .declined.2, .declined.3, ...
  for (int n = 2; std::filesystem::exists(std::filesystem::symlink_status(kept, ec)); ++n)
    kept = autosave.parent_path() / fileNameWithSuffix(name, ".declined." + std::to_string(n));
  std::filesystem::rename(autosave, kept, ec);
  if (ec) {
    sayError("autosave not recovered, and could not be kept aside: " + ec.message());
    return false;
  }
  say("autosave not recovered; kept as " + kept.string());
  return true;
}

void StudioController::autosaveNow() {
  since_autosave_s_ = 0;
  if (!unsaved()) return;
  if (!lock_) {
    // Its autosave is the other studio's: neither replaced nor removed (said; see lockConflict).
    last_autosave_failed_ = true;
    return sayError("autosave: not written: " + lock_conflict_);
  }
  if (isStuck(project_path_)) {
    // Writing there would replace the earlier session's work it could not keep aside.
    last_autosave_failed_ = true;
    return sayError("autosave: not written: " + autosavePathFor(project_path_).string() +
                    " holds an earlier session's work that could not be kept aside; save to keep "
                    "this session's changes");
  }
  if (!keepUnansweredAutosave(project_path_)) {
    // The earlier session's autosave is still in the way: not written over, and this session's
    // changes are not kept either (said; quitting reports them lost).
    last_autosave_failed_ = true;
    return;
  }
  writer_.autosave(project_path_, snapshot(), stamp());
}

bool StudioController::keepUnansweredAutosave(const std::filesystem::path& project) {
  // Once per opened project; it waits for writes on their way, if any, not to race them. Until
  // one is kept aside (a failed rename), every write that would replace it asks again.
  // Never past one that could not be kept aside: once the project is saved it is no longer
  // newer than the file, and would read as answered (then written over and removed).
  if (isStuck(project)) return false;
  if (recovery_answered_) return true;
  if (!lock_) return false;  // beside a project another studio has open: its autosave is live
  writer_.waitIdle();
  const auto unanswered = unansweredAutosave(project);
  if (unanswered && !keepAside(*unanswered)) {
    stuck_autosaves_.insert(*unanswered);
    return false;
  }
  recovery_answered_ = true;
  return true;
}

}  // namespace xmogen::ui
