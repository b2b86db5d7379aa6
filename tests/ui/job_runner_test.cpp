// ui/job_runner.h: jobs run in order on a thread of background priority (the job nice value on
// Linux), leaving the calling (UI) thread's priority as it was, still getting CPU while other
// work keeps every core busy, and a job's exception comes back from poll() named after the job.
#include "ui/job_runner.h"

#include <catch2/catch.hpp>

#ifdef __linux__
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>
#endif

#include <algorithm>
#include <atomic>
#include <chrono>
#include <ctime>
#include <stdexcept>
#include <thread>
#include <vector>

namespace xmogen::ui {
namespace {

TEST_CASE("jobs run in order, their UI parts in poll(), errors named after the job", "[ui][jobs]") {
  JobRunner jobs;
  std::vector<int> order;
  for (int i = 0; i < 3; ++i)
    jobs.submit("job" + std::to_string(i), [&order, i](JobContext&) -> std::function<void()> {
      return [&order, i] { order.push_back(i); };
    });
  jobs.submit("broken", [](JobContext&) -> std::function<void()> {
    throw std::runtime_error("no such species");
  });
  jobs.waitIdle();
  CHECK(order.empty());  // UI parts wait for poll(), on this thread
  const std::vector<std::string> errors = jobs.poll();
  CHECK(order == std::vector<int>{0, 1, 2});
  REQUIRE(errors.size() == 1);
  CHECK(errors[0] == "broken: no such species");
  CHECK_FALSE(jobs.busy());
}

#ifdef __linux__
TEST_CASE("a job runs at background priority and the UI thread keeps its own", "[ui][jobs]") {
  const int ui_policy = ::sched_getscheduler(0);
  const int ui_nice = ::getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()));
  std::atomic<int> policy{-1}, nice{-100};
  {
    JobRunner jobs;
    jobs.submit("probe", [&](JobContext&) -> std::function<void()> {
      policy = ::sched_getscheduler(0);
      nice = ::getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()));
      return {};
    });
    jobs.waitIdle();
  }
  CHECK(policy == SCHED_OTHER);  // not SCHED_IDLE: see the next test
  CHECK(nice == JobRunner::kJobNice);
  CHECK(::sched_getscheduler(0) == ui_policy);
  CHECK(::getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid())) == ui_nice);
}

// The ninth session's SCHED_IDLE made a job wait for any other program to leave a core free: an
// export got 0.9 s of CPU in 150 s beside two busy loops. Here one normal-priority busy thread per
// core runs while a job burns 50 ms of its own CPU time; at nice 10 it gets about a tenth of a
// core and needs about 0.5 s, where SCHED_IDLE's share (about 0.3%) needs over 15 s.
TEST_CASE("a job still gets CPU while other work keeps every core busy", "[ui][jobs]") {
  using Clock = std::chrono::steady_clock;
  const auto thread_cpu_s = [] {
    timespec t{};
    ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  };
  std::atomic<bool> stop{false};
  std::vector<std::thread> busy;
  for (unsigned i = 0; i < std::max(2u, std::thread::hardware_concurrency()); ++i)
    busy.emplace_back([&stop] {
      while (!stop.load(std::memory_order_relaxed)) {
      }
    });
  std::atomic<double> wall_s{-1};
  JobRunner jobs;
  jobs.submit("burn", [&](JobContext&) -> std::function<void()> {
    const double cpu0 = thread_cpu_s();
    const auto t0 = Clock::now();
    const auto give_up = t0 + std::chrono::seconds(20);
    while (thread_cpu_s() - cpu0 < 0.05 && Clock::now() < give_up) {
    }
    wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    return {};
  });
  jobs.waitIdle();
  stop = true;
  for (std::thread& t : busy) t.join();
  INFO("50 ms of the job's CPU took " << wall_s.load() << " s of wall time");
  // CPU time cannot outrun wall time, but the two clocks tick differently: a millisecond of
  // slack (measured once: 0.0499985 s of wall for 0.05 s of CPU).
  CHECK(wall_s.load() >= 0.049);
  CHECK(wall_s.load() < 8.0);
}
#endif

}  // namespace
}  // namespace xmogen::ui
