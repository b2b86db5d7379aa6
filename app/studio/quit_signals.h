// SIGINT (Ctrl+C, also under `make studio`), SIGTERM and SIGHUP make the studio quit the way
// closing its window does, instead of killing it with unsaved work unwritten: the handler only
// records which signal came (a lock-free std::atomic<int>, async-signal-safe), and the frame
// loops (the window's or --frames' in studio_app.cpp, the script's frames-run and wait) see
// quitSignal() at their next frame and stop; the studio then keeps unsaved changes in the
// autosave and exits 128 + the signal's number.
//
// The handler is installed with SA_RESETHAND: the first signal of a kind restores the default
// action, so a second one while the studio quits (a generation slow to cancel, a stuck disk)
// ends it at once, as users expect of a second Ctrl+C.
#pragma once

namespace xmogen::studio {

// Installs the handler for SIGINT, SIGTERM and SIGHUP, except where the signal is ignored on
// entry (`nohup` ignores SIGHUP, a shell's background job SIGINT: they stay ignored).
void installQuitSignalHandlers();

// The signal that asked the studio to quit (SIGINT, SIGTERM or SIGHUP), or 0 when none came.
int quitSignal();

// "SIGINT", "SIGTERM", "SIGHUP" ("signal" for another number).
const char* quitSignalName(int signal);

// What a script throws when a quit signal stops it between frames (studio_app.cpp catches it).
struct QuitSignalled {
  int signal = 0;
};

}  // namespace xmogen::studio
