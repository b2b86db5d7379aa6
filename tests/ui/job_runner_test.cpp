// ui/job_runner.h: jobs run in order on a thread of background priority (SCHED_IDLE and the
// job nice value on Linux), leaving the calling (UI) thread's priority as it was, and a job's
// exception comes back from poll() named after the job.
#include "ui/job_runner.h"

#include <catch2/catch.hpp>

#ifdef __linux__
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>
#endif

#include <atomic>
#include <stdexcept>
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
  CHECK(policy == SCHED_IDLE);
  CHECK(nice == JobRunner::kJobNice);
  CHECK(::sched_getscheduler(0) == ui_policy);
  CHECK(::getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid())) == ui_nice);
}
#endif

}  // namespace
}  // namespace xmogen::ui
