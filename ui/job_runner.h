// The studio's background work: one worker thread running jobs in order (generation, CGAE
// previews, export), so the UI thread never waits on LibTorch or the disk. A job reports
// progress and checks cancel through its JobContext, and finishes by posting a function that the
// UI thread runs in poll() (results change the document only there, between frames).
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace xmogen::ui {

struct JobContext {
  std::atomic<bool> cancel{false};
  std::atomic<int> done{0}, total{0};  // progress, e.g. sampler iterations
};

// Makes the calling thread background work: nice value `nice` (Linux; threads it starts, such as
// LibTorch's and llvmpipe's, inherit it), so the UI thread gets a contended core first.
// Deliberately not SCHED_IDLE, which the ninth session added: a SCHED_IDLE thread runs only
// on a core nothing else wants, so while any other program keeps the cores busy a generation,
// an export or a save waits for it to end (docs/PERFORMANCE.md: an export test got 0.9 s of CPU in
// 150 s beside two busy loops), and an unprivileged thread cannot leave SCHED_IDLE again. A nice
// thread still gets its share (nice 10 against nice 0: about a tenth of a core).
// False where the nice value could not be set (or elsewhere than Linux): the thread runs on at
// its priority, which costs frame time, not correctness.
bool lowerThisThreadsPriority(int nice);

class JobRunner {
 public:
  using Work = std::function<std::function<void()>(JobContext&)>;  // returns the UI-thread part

  // The worker thread's nice value (higher = lower priority than the UI thread's 0).
  static constexpr int kJobNice = 10;

  JobRunner();
  ~JobRunner();  // cancels what runs, drops what waits, joins
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  // Queues a job named `label` ("generate", "export"). An exception thrown by the work is
  // caught and reported by poll() as that job's error.
  void submit(std::string label, Work work);
  // UI thread: runs the finished jobs' UI parts; returns the errors raised since the last call
  // ("generate: no such species ...").
  std::vector<std::string> poll();

  bool busy() const;                 // a job runs or waits
  std::string currentLabel() const;  // "" when idle
  // A job named `label` runs, waits, or has finished with a UI part poll() has not run yet.
  bool holds(const std::string& label) const;
  float progress() const;  // 0..1 of the running job, 0 when idle
  void cancelCurrent();    // the running job's cancel flag (it stops at a checkpoint)
  // Blocks until every queued job has run and poll() has something to apply (tests, scripts).
  void waitIdle() const;

 private:
  void loop();

  mutable std::mutex mutex_;
  mutable std::condition_variable wake_, idle_;
  std::deque<std::pair<std::string, Work>> queue_;
  std::vector<std::pair<std::string, std::function<void()>>> finished_;  // label, UI part
  std::vector<std::string> errors_;
  std::string current_label_;
  JobContext* current_ = nullptr;
  bool running_ = false, stop_ = false;
  std::thread thread_;
};

}  // namespace xmogen::ui
