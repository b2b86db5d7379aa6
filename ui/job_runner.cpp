#include "ui/job_runner.h"

#ifdef __linux__
#include <sys/resource.h>
#include <unistd.h>
#endif

namespace xmogen::ui {

bool lowerThisThreadsPriority(int nice) {
#ifdef __linux__
  // Per thread on Linux: PRIO_PROCESS with a thread id sets that thread's nice value only.
  return ::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), nice) == 0;
#else
  (void)nice;
  return false;
#endif
}

JobRunner::JobRunner() : thread_([this] { loop(); }) {}

JobRunner::~JobRunner() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    queue_.clear();
    if (current_) current_->cancel = true;
  }
  wake_.notify_all();
  thread_.join();
}

void JobRunner::submit(std::string label, Work work) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.emplace_back(std::move(label), std::move(work));
  }
  wake_.notify_all();
}

std::vector<std::string> JobRunner::poll() {
  std::vector<std::pair<std::string, std::function<void()>>> finished;
  std::vector<std::string> errors;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    finished.swap(finished_);
    errors.swap(errors_);
  }
  for (auto& [label, apply] : finished) {
    try {
      if (apply) apply();
    } catch (const std::exception& e) {
      errors.push_back(label + ": " + e.what());  // named like the job thread's errors
    } catch (...) {
      errors.push_back(label + ": failed (not a std::exception)");
    }
  }
  return errors;
}

bool JobRunner::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_ || !queue_.empty();
}

std::string JobRunner::currentLabel() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_ ? current_label_ : std::string();
}

bool JobRunner::holds(const std::string& label) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (running_ && current_label_ == label) return true;
  for (const auto& queued : queue_)
    if (queued.first == label) return true;
  for (const auto& done : finished_)
    if (done.first == label) return true;
  return false;
}

float JobRunner::progress() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!current_ || current_->total <= 0) return 0;
  return static_cast<float>(current_->done) / static_cast<float>(current_->total);
}

void JobRunner::cancelCurrent() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (current_) current_->cancel = true;
}

void JobRunner::waitIdle() const {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [&] { return !running_ && queue_.empty(); });
}

void JobRunner::loop() {
  // Jobs run as background work (nice kJobNice): on a machine with few cores (and with software
  // GL, whose drawing threads share them), the frame being drawn gets the CPU first and the job
  // the rest, so a generation slows the studio's frames as little as it can. (Linux: per thread,
  // and threads LibTorch starts from here inherit it.)
  lowerThisThreadsPriority(kJobNice);
  for (;;) {
    std::pair<std::string, Work> job;
    JobContext context;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      job = std::move(queue_.front());
      queue_.pop_front();
      running_ = true;
      current_label_ = job.first;
      current_ = &context;
    }
    std::function<void()> apply;
    std::string error;
    try {
      apply = job.second(context);
    } catch (const std::exception& e) {
      error = job.first + ": " + e.what();
    } catch (...) {  // an escape from the worker thread would end the process
      error = job.first + ": failed (not a std::exception)";
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (apply) finished_.emplace_back(job.first, std::move(apply));
      if (!error.empty()) errors_.push_back(error);
      running_ = false;
      current_ = nullptr;
      current_label_.clear();
    }
    idle_.notify_all();
  }
}

}  // namespace xmogen::ui
