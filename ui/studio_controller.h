// The studio's document and everything that changes it, with no ImGui in it: the panels call
// these, the tests and `xmogen-studio --script` call them directly. Owns the project and its
// undo history, the playback and timeline state, the background jobs (generation, previews,
// export) and the saves and autosaves (written by ui/project_writer's thread from a snapshot).
// Single-threaded by contract: call it from the UI thread only; jobs and writes come back
// through tick().
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/playback_controller.h"
#include "core/project_history.h"
#include "core/project_lock.h"
#include "core/timeline_view.h"
#include "ui/job_runner.h"
#include "ui/motion_service.h"
#include "ui/project_writer.h"

namespace xmogen::ui {

class StudioController {
 public:
  // `service` may be null (no model bundle): generation then says so instead of running.
  // `project_path` is where Ctrl+S saves and the autosave lives beside (FILE.autosave).
  StudioController(std::unique_ptr<MotionService> service, std::filesystem::path project_path);
  ~StudioController();

  // ---- the document
  const Project& project() const { return history_.current(); }
  const ProjectHistory& history() const { return history_; }
  const Take* selectedTake() const { return project().find(project().selected_take); }
  BodyPlan planOf(const Take& take) const;
  void selectTake(int id);
  void setStatus(int id, TakeStatus status);  // accept / reject
  // Removes a take, one undo step: takes made from it keep no link to it (a project names only
  // its own takes as sources), a mask on it goes, and a neighbouring take is selected.
  // Refused (said, false) while a job that makes takes is on its way: it may name it a source.
  bool deleteTake(int id);
  // Renames a take, one undo step; a blank name or one that is not valid UTF-8 is refused.
  bool renameTake(int id, const std::string& name);
  void setMask(int take, FrameSpan range);  // empty range: clears the mask
  void clearMask();
  // Both refuse (said, false) while a job that makes takes runs or waits: see takeJobPending().
  bool undo();
  bool redo();
  // "generate", "regenerate" or "transition" while such a job runs, waits or has a result not yet
  // added; "" otherwise. Its takes are added on top of the state they find, so an undo in the
  // meantime would lose its redo step.
  std::string takeJobPending() const;

  // ---- generation (background; each result is a new take, selected, and autosaved)
  bool hasModel() const { return service_ != nullptr; }
  const MotionService* service() const { return service_.get(); }
  void generate(const GenerateRequest& request);
  // Regenerates the mask's range of its take from `prompt` (a new take, origin edited).
  void regenerateMask(const std::string& prompt, uint64_t seed, QualityPreset quality);
  // A new take: take a, a bridge of bridge_frames, take b.
  void transition(int take_a, int take_b, int bridge_frames, const std::string& prompt,
                  uint64_t seed, QualityPreset quality);
  // The CGAE's T-pose of any animal name (speciesPreview() when it is back; an unknown name
  // leaves the reason and near matches in speciesPreviewError(), and the preview as it was).
  void previewSpecies(const std::string& name, uint64_t seed, double temperature);
  const std::optional<SkeletonPreview>& speciesPreview() const { return species_preview_; }
  const std::string& speciesPreviewError() const { return species_preview_error_; }
  // Bone-length overrides of the preview (the Invent sliders): scales bone j-1 of the preview,
  // or every bone of a group; false (said, nothing changed) when a length would leave
  // [kMinBoneM, kMaxBoneM] (core/bones_file.h).
  bool scalePreviewBone(int bone, double scale);
  bool scalePreviewBones(const std::vector<int>& bones, double scale);
  // Invent's bones files (core/bones_file.h, what `xmogen generate --bones` reads), so a skeleton
  // made with the sliders outlives the session and travels to the CLI and back:
  //  - save: the preview's bones as shown, with its species' name, written atomically; false
  //    when not written (why, naming the file, in messages());
  //  - load: a file's bones onto the preview. The file's species when it names one (previewed
  //    first, in the background, when it is not the one shown), else the preview's. Returns the
  //    species the bones go onto, or "" when refused (the reason, naming the file and the field,
  //    in speciesPreviewError(); the preview stays as it was).
  bool savePreviewBones(const std::filesystem::path& path);
  std::string loadPreviewBones(const std::filesystem::path& path);

  // ---- the panels' draft (core/studio_project.h ProjectDraft): the Prompt panel's request and
  // Invent's preview, written with every save and autosave and brought back by open() and
  // recover(), so a typed prompt or a tuned skeleton outlives a crash; not undoable. The Prompt
  // panel's fields are the UI's (setRequestDraft, every frame), the preview's the controller's.
  const ProjectDraft& draft() const { return draft_; }
  // Bumped whenever open() or recover() brings a draft from a file: the panels show it then.
  uint64_t draftEpoch() const { return draft_epoch_; }
  // Changes with every open() and recover(): a new document (the UI asks about its autosave).
  uint64_t documentEpoch() const { return document_epoch_; }
  // The Prompt panel's fields and Invent's name (the preview fields of `fields` are ignored).
  // A change is an unsaved change, except the first after start or after opening a file with
  // no draft: that one is what the panels showed, nothing typed yet.
  void setRequestDraft(const ProjectDraft& fields);
  // The takes (the history) or the draft differ from what the project file holds.
  bool unsaved() const { return history_.dirty() || draft_revision_ != draft_saved_revision_; }

  // ---- export (background): the selected take, or its [begin, end) frames, at fps
  // (.glb/.bvh/.npy/.gif; .png: the playhead's frame); a .glb with the bone mesh unless
  // `bone_mesh` is false (core/gltf_export.h).
  void exportTake(int take, const std::filesystem::path& path, double fps,
                  std::optional<FrameSpan> range = std::nullopt, bool bone_mesh = true);

  // While a generation runs: its first variant as filled in so far, after each sampler iteration
  // (null when none runs). Set from the job thread, read by the viewport.
  struct LivePreview {
    std::shared_ptr<const MotionClip> clip;
    BodyPlan plan = BodyPlan::kBiped;
    int iteration = 0, iterations = 0;
  };
  LivePreview livePreview() const;

  bool busy() const { return jobs_.busy(); }
  std::string jobLabel() const { return jobs_.currentLabel(); }
  float jobProgress() const { return jobs_.progress(); }
  void cancelJob() { jobs_.cancelCurrent(); }
  // Blocks until the job queue is empty, then applies the results, then flushWrites() (scripts).
  void waitForJobs();

  // ---- files
  // Saves and autosaves are written in the background, in the order asked for, from a snapshot
  // of the project as it is when asked; their outcome ("saved FILE", "save: why") is said when
  // tick() or flushWrites() sees it, and only then does a save mark the project clean (the state
  // it wrote: edits made meanwhile stay dirty) and saveAs() change projectPath().
  const std::filesystem::path& projectPath() const { return project_path_; }
  // Non-empty when another studio had projectPath() open when this one was made ("... is open
  // in another studio (pid 1234)"): the app refuses to start, and saves and autosaves to it are
  // refused. open() and saveAs() refuse a path another studio has open the same way.
  const std::string& lockConflict() const { return lock_conflict_; }
  // Where the last Save As went (else projectPath()); removes the autosave there unless it is
  // an earlier session's that could not be kept aside.
  void save();
  // A Save As onto a file that is another project (it exists, and is neither the open project
  // nor where the last Save As went) replaces it only with `replace_other`; without, it is
  // refused and said, so that a path typed to open a project does not overwrite it (the panel
  // asks first, see replacesOtherFile()).
  void saveAs(const std::filesystem::path& path, bool replace_other = false);
  bool replacesOtherFile(const std::filesystem::path& path) const;
  // Blocks until every save and autosave asked for is written, then applies their outcomes
  // (tests, scripts, quitting). The destructor writes what is queued too, without applying.
  void flushWrites();
  bool writing() const { return writer_.busy(); }
  // Loads a project; a refused file (ProjectFileError) leaves the open project as it was, and
  // so does a running job (its result would land in the wrong project). Unsaved changes of
  // the closed project are autosaved first, and if that autosave fails the open is refused
  // (the project stays open, with its changes) rather than lose them.
  void open(const std::filesystem::path& path);
  // The autosave offered at start (core/project_autosave.h), if any.
  std::optional<std::filesystem::path> recoveryOffer(std::string* why = nullptr) const;
  void recover(const std::filesystem::path& autosave);
  // Declines the offered autosave: it is kept aside as FILE.autosave.declined (or .declined.2,
  // .3, ...: one kept by an earlier session is never replaced), so a wrong click loses nothing.
  // An autosave nobody answered for is kept aside the same way before this session's first
  // autosave or save of that project would replace or remove it.
  void declineRecovery(const std::filesystem::path& autosave);
  // Whether the recovery offer was answered already (by --recover or the prompt).
  bool recoveryAnswered() const { return recovery_answered_; }
  void autosaveNow();
  // Whether the latest autosave of the open project failed (or was not written, to spare an
  // earlier session's): what quitting reports as changes not kept.
  bool lastAutosaveFailed() const { return last_autosave_failed_; }
  double autosaveInterval() const { return 60.0; }

  // ---- per frame (UI thread): playback, finished jobs, the autosave timer.
  void tick(double dt_s);

  PlaybackController playback;
  TimelineView timeline;
  // Messages for the status bar and the log, newest last (the newest 200): a success as a
  // sentence ("saved FILE"), a failure of a job or a file as "LABEL: what". Which of them are
  // failures is kept beside them, never read back from the text (a file name may hold ": ").
  const std::vector<std::string>& messages() const { return messages_; }
  bool messageIsError(size_t index) const { return message_is_error_.at(index); }
  void say(std::string message);
  void sayError(std::string message);

 private:
  void commit(std::string label, Project next);
  // Before the first write of this session that would replace or remove the autosave beside
  // `project` (an autosave, a save, a Save As over it): one left by an earlier session that
  // nobody answered for is kept aside (declineRecovery).
  // False (said) when it is there and could not be moved: then nothing may be written over it.
  bool keepUnansweredAutosave(const std::filesystem::path& project);
  // Renames an autosave to the first free FILE.autosave.declined[.N], and says so; false (said
  // as an error) when the rename fails.
  bool keepAside(const std::filesystem::path& autosave);
  // Adds finished takes as one undoable edit, unless the document changed since `epoch`.
  void addMotions(const std::string& label, std::vector<Take> takes,
                  const std::vector<BodyPlan>& plans, uint64_t epoch);
  void fitPlaybackToSelection();
  // UI thread: applies the outcomes of the finished saves and autosaves.
  void applyWrites();
  ProjectWriter::Stamp stamp() const {
    return {history_epoch_, history_.revision(), draft_revision_};
  }
  // The project as written: the document with the panels' draft.
  Project snapshot() const;
  void changeDraft(const ProjectDraft& next);  // a new revision when it differs
  void notePreview();                          // Invent's preview (or none) into the draft
  // The preview of `species` (resolved by the CGAE, in the background) on `bones`; `said` on
  // success, errors prefixed with `what`.
  void showPreviewOn(const std::string& species, const BoneLengths& bones, std::string said,
                     std::string what);
  // open() / recover(): the loaded file's draft becomes the panels' (and the preview is shown
  // again); `saved`: it is what the project file holds.
  void takeDraftFrom(Project& loaded, bool saved);
  static QualityPreset presetOf(const Take& take, const MotionService* service);

  // Whether a job's result still belongs to the document it was started on: open() and
  // recover() start a new one, whose takes have other ids.
  bool sameDocument(uint64_t epoch) const { return epoch == document_epoch_; }
  // The lock of `path`: taken now, or the pending Save As's; nullopt when it is lock_ already,
  // or when another studio holds it (said as "VERB: PATH is open in another studio (pid N)").
  // `refused` says which; nullopt without a refusal is the open project's own lock_.
  std::optional<ProjectLock> lockFor(const std::filesystem::path& path, const std::string& verb,
                                     bool* refused);

  std::unique_ptr<MotionService> service_;
  ProjectHistory history_;
  std::filesystem::path project_path_;
  std::filesystem::path save_path_;  // where Ctrl+S saves: the last Save As asked for
  std::map<int, BodyPlan> plans_;    // per take id, from generation (else inferred)
  std::optional<SkeletonPreview> species_preview_;
  std::string species_preview_error_;
  ProjectDraft draft_;
  uint64_t draft_revision_ = 0, draft_saved_revision_ = 0, draft_epoch_ = 0;
  bool adopt_next_draft_ = true;  // see setRequestDraft
  double since_autosave_s_ = 0;
  mutable std::mutex live_mutex_;
  LivePreview live_;
  std::vector<std::string> messages_;
  std::vector<bool> message_is_error_;  // beside messages_
  uint64_t document_epoch_ = 0;
  // Which ProjectHistory: open() starts a new one, whose revisions start again at 0, so a save
  // of the closed project that comes back late marks nothing and moves no path.
  uint64_t history_epoch_ = 0;
  int highest_take_id_ = 0;  // ids are never reused in a session, even after an undo
  bool recovery_answered_ = false;
  bool last_autosave_failed_ = false;  // the latest autosave of the open project's (for open())
  // One studio per project file (core/project_lock.h): the open project's, and the one a Save As
  // on its way will move to. Destroyed after the writer, which finishes their writes first.
  std::optional<ProjectLock> lock_, save_as_lock_;
  std::string lock_conflict_;
  std::string draft_refusal_;  // the last draft setRequestDraft refused, said once
  // Earlier sessions' autosaves that could not be kept aside: saves go ahead without them, and
  // nothing of this session writes over or removes them.
  std::set<std::filesystem::path> stuck_autosaves_;
  bool isStuck(const std::filesystem::path& project) const;  // its autosave is one of them
  void dropStaleSaveAsLock(const ProjectWriter::Result& r);
  // Writes only its own copies; destroyed after the jobs (which never reach it from their
  // thread), finishing the queued writes first.
  ProjectWriter writer_;
  // Last: destroyed first, so the job thread is joined before anything it touches goes.
  JobRunner jobs_;
};

// A take's body plan when nothing recorded it (a loaded project): quadrupeds stand on their
// wrists, bipeds hold them well above the floor.
BodyPlan inferPlan(const MotionClip& clip);

}  // namespace xmogen::ui
