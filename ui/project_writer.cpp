#include "ui/project_writer.h"

#include <algorithm>
#include <exception>

#include "core/project_autosave.h"
#include "core/project_file.h"
#include "ui/job_runner.h"

namespace xmogen::ui {

ProjectWriter::ProjectWriter(Hook before_each)
    : before_each_(std::move(before_each)), thread_([this] { loop(); }) {}

ProjectWriter::~ProjectWriter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;  // the loop ends once the queue is empty
  }
  wake_.notify_all();
  thread_.join();
}

void ProjectWriter::save(const std::filesystem::path& project, Project state, Stamp stamp,
                         std::vector<std::filesystem::path> also_discard, bool keep_own_autosave) {
  push({Kind::kSave, project, std::move(state), stamp, std::move(also_discard), keep_own_autosave});
}

void ProjectWriter::autosave(const std::filesystem::path& project, Project state, Stamp stamp) {
  push({Kind::kAutosave, project, std::move(state), stamp, {}});
}

void ProjectWriter::discardAutosave(const std::filesystem::path& project) {
  push({Kind::kDiscardAutosave, project, {}, {}, {}});
}

void ProjectWriter::push(Task task) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (task.kind == Kind::kAutosave)  // rule 3: the waiting one leaves, the newer one queues
      queue_.erase(std::remove_if(queue_.begin(), queue_.end(),
                                  [&](const Task& t) {
                                    return t.kind == Kind::kAutosave && t.project == task.project;
                                  }),
                   queue_.end());
    queue_.push_back(std::move(task));
  }
  wake_.notify_all();
}

std::vector<ProjectWriter::Result> ProjectWriter::poll() {
  std::vector<Result> out;
  std::lock_guard<std::mutex> lock(mutex_);
  out.swap(finished_);
  return out;
}

bool ProjectWriter::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_ || !queue_.empty();
}

void ProjectWriter::waitIdle() const {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [&] { return !running_ && queue_.empty(); });
}

bool ProjectWriter::run(const Task& task, Result* result) {
  *result = {task.kind, task.project, task.stamp, {}};
  try {
    if (before_each_) before_each_(task.kind, task.project, task.stamp);
    switch (task.kind) {
      case Kind::kSave:
        saveProject(task.project, task.state);
        // Rule 2: here, not when the result is polled, so no autosave queued behind this save
        // can be removed by it, and none queued before it can outlive it.
        if (!task.keep_own_autosave) {
          xmogen::discardAutosave(task.project);
          saved_without_autosave_[task.project] = task.stamp;
        }
        for (const auto& other : task.discard) {
          xmogen::discardAutosave(other);
          saved_without_autosave_[other] = task.stamp;
        }
        return true;
      case Kind::kAutosave: {
        const auto clean = saved_without_autosave_.find(task.project);
        if (clean != saved_without_autosave_.end() && clean->second == task.stamp)
          return true;  // rule 4
        writeAutosave(task.project, task.state);
        saved_without_autosave_.erase(task.project);
        return true;
      }
      case Kind::kDiscardAutosave:
        xmogen::discardAutosave(task.project);
        return false;
    }
  } catch (const std::exception& e) {
    result->error = e.what();  // core's writers name the file
  } catch (...) {              // an escape from the worker thread would end the process
    result->error = task.project.string() + ": not written (not a std::exception)";
  }
  return task.kind != Kind::kDiscardAutosave;
}

void ProjectWriter::loop() {
  // Below the UI's priority, like the jobs (ui/job_runner.h): the frame being drawn gets the CPU
  // first; a save that takes a little longer costs nothing.
  lowerThisThreadsPriority(JobRunner::kJobNice);
  for (;;) {
    Task task;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, and every queued task has run (rule 5)
      task = std::move(queue_.front());
      queue_.pop_front();
      running_ = true;
    }
    Result result;
    const bool report = run(task, &result);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (report) finished_.push_back(std::move(result));
      running_ = false;
    }
    idle_.notify_all();
  }
}

}  // namespace xmogen::ui
