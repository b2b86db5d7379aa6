// The studio's project files written off the UI thread: one worker thread that saves projects and
// writes their autosaves (core/project_file.h, core/project_autosave.h), so the tenth of a second
// a 12 MB project takes to serialise never lands in a frame. The UI thread hands over a copy of
// the Project (cheap: takes share their motion) and learns each outcome from poll(). Separate from
// ui/job_runner, whose generation jobs keep it busy for seconds.
//
// Rules of the queue:
//  1. tasks run one at a time, in the order they were asked for;
//  2. a save removes the autosave of its project (and of the projects it names) on the worker,
//     right after its own write succeeded: an autosave asked for before the save never outlives
//     it, one asked for after it is written after it and stays. A save asked with
//     keep_own_autosave leaves its project's (an earlier session's the studio could not keep
//     aside);
//  3. an autosave takes the place of a waiting (not started) autosave of the same project, which
//     leaves the queue: at most one autosave per project waits, and the newer one runs after
//     everything asked for before it. Saves are never dropped or merged;
//  4. an autosave of the very state (same Stamp) that a save wrote, of a project whose autosave
//     that save removed (rule 2) and none was written since, is skipped: a project file holds
//     that state already (the studio autosaves a dirty project on open and on quitting, and a
//     project is dirty until the result of its save has come back);
//  5. the destructor runs every queued task before the thread ends: a save asked for just before
//     quitting is written. The worker touches nothing but its own copies.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/studio_project.h"

namespace xmogen::ui {

class ProjectWriter {
 public:
  enum class Kind { kSave, kAutosave, kDiscardAutosave };

  // Which state of which document a task writes: opaque to the writer (compared for rule 4),
  // handed back in its Result. The studio uses (its history's epoch, the history's revision,
  // the revision of the panels' draft).
  struct Stamp {
    uint64_t document = 0;
    uint64_t revision = 0;
    uint64_t draft = 0;
    bool operator==(const Stamp& o) const {
      return document == o.document && revision == o.revision && draft == o.draft;
    }
  };

  // One finished save or autosave (a discard reports nothing).
  struct Result {
    Kind kind = Kind::kSave;
    std::filesystem::path project;  // the project file (an autosave's: the file it sits beside)
    Stamp stamp;
    std::string error;  // empty: written (or skipped, rule 4); else why, naming the file
  };

  // Tests: runs on the worker before each task, e.g. to hold the worker while tasks queue up.
  using Hook = std::function<void(Kind, const std::filesystem::path& project, const Stamp&)>;

  explicit ProjectWriter(Hook before_each = {});
  ~ProjectWriter();  // runs what is queued (rule 5), joins
  ProjectWriter(const ProjectWriter&) = delete;
  ProjectWriter& operator=(const ProjectWriter&) = delete;

  // Writes `state` to `project`, then removes the autosaves of `project` and of `also_discard`;
  // with `keep_own_autosave` the one of `project` stays (an earlier session's that could not be
  // kept aside: the save must not be refused for it, nor remove it).
  void save(const std::filesystem::path& project, Project state, Stamp stamp,
            std::vector<std::filesystem::path> also_discard = {}, bool keep_own_autosave = false);
  // Writes `state` as the autosave of `project` (FILE.autosave).
  void autosave(const std::filesystem::path& project, Project state, Stamp stamp);
  // Removes the autosave of `project`, after whatever was asked for before.
  void discardAutosave(const std::filesystem::path& project);

  // The results finished since the last call, in the order the tasks ran (any thread; the studio
  // calls it from the UI thread).
  std::vector<Result> poll();
  bool busy() const;      // a task runs or waits
  void waitIdle() const;  // blocks until every queued task has run

 private:
  struct Task {
    Kind kind = Kind::kSave;
    std::filesystem::path project;
    Project state;
    Stamp stamp;
    std::vector<std::filesystem::path> discard;
    bool keep_own_autosave = false;
  };
  void push(Task task);
  void loop();
  bool run(const Task& task, Result* result);  // false: nothing to report

  mutable std::mutex mutex_;
  mutable std::condition_variable wake_, idle_;
  std::deque<Task> queue_;
  std::vector<Result> finished_;
  bool running_ = false, stop_ = false;
  const Hook before_each_;
  // Worker only: per project, the stamp of the save that removed its autosave, while no autosave
  // of it has been written since (rule 4).
  std::map<std::filesystem::path, Stamp> saved_without_autosave_;
  std::thread thread_;  // last: starts after everything it uses
};

}  // namespace xmogen::ui
