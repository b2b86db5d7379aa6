#include "app/studio/quit_signals.h"

#include <atomic>
#include <csignal>
#include <initializer_list>

namespace xmogen::studio {

namespace {

// Written by the handler (on whichever thread the signal lands), read by the UI thread.
std::atomic<int> g_quit_signal{0};
static_assert(std::atomic<int>::is_always_lock_free,
              "the signal handler may only touch a lock-free atomic");

extern "C" void onQuitSignal(int signal) { g_quit_signal.store(signal); }

}  // namespace

void installQuitSignalHandlers() {
  // Ctrl+C reaches the whole process group: under `xmogen-studio | tee log` the reader is gone
  // before the studio says it is quitting, and SIGPIPE would end it before the autosave. A
  // write to a closed pipe then fails (EPIPE), which the studio's output ignores.
  std::signal(SIGPIPE, SIG_IGN);
  for (int signal : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old = {};
    if (sigaction(signal, nullptr, &old) != 0 || old.sa_handler == SIG_IGN) continue;
    struct sigaction action = {};
    action.sa_handler = onQuitSignal;
    sigemptyset(&action.sa_mask);
    // SA_RESETHAND: a second signal of the kind takes the default action (ends the studio).
    // SA_RESTART: the job and writer threads' reads and writes go on rather than fail EINTR.
    action.sa_flags = SA_RESETHAND | SA_RESTART;
    sigaction(signal, &action, nullptr);
  }
}

int quitSignal() { return g_quit_signal.load(); }

const char* quitSignalName(int signal) {
  switch (signal) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
  }
  return "signal";
}

}  // namespace xmogen::studio
