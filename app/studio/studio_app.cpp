#include "app/studio/studio_app.h"

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include "app/studio/glfw_host.h"
#include "app/studio/offscreen_host.h"
#include "app/studio/quit_signals.h"
#include "app/studio/studio_bench.h"
#include "app/studio/studio_messages.h"
#include "app/studio/studio_script.h"
#include "core/project_autosave.h"
#include "core/project_lock.h"

namespace xmogen::studio {

namespace {

namespace fs = std::filesystem;

// Prints the messages new since the cursor's last look, and returns them.
std::vector<StudioMessage> printMessages(MessageCursor& cursor,
                                         const ui::StudioController& controller) {
  std::vector<StudioMessage> messages = cursor.next(controller);
  for (const StudioMessage& m : messages) std::cout << "studio: " << m.text << "\n";
  std::cout.flush();
  return messages;
}

std::unique_ptr<ui::MotionService> openModel(const StudioOptions& o) {
  try {
    return ui::MotionService::open(o.model, o.threads);
  } catch (const std::exception& e) {
    std::cerr << "xmogen-studio: warning: no model, generation is off (" << e.what()
              << "); pass --model DIR\n";
    return nullptr;
  }
}

// Opens the project file when it exists; refuses to start over one that does not load (a save
// would replace the user's file with an empty project).
void openProject(ui::StudioController& controller, const fs::path& project, MessageCursor& cursor) {
  if (!fs::exists(project)) {
    std::cout << "studio: new project " << project.string() << " (written at the first save)\n";
    return;
  }
  controller.open(project);
  for (const StudioMessage& m : cursor.next(controller)) {
    if (m.error)
      throw std::runtime_error(m.text +
                               " (not starting over it: move it away or pass another --project)");
    std::cout << "studio: " << m.text << "\n";
  }
}

void offerRecovery(ui::StudioController& controller, bool recover, bool headless,
                   MessageCursor& cursor) {
  std::string why;
  const std::optional<fs::path> offer = controller.recoveryOffer(&why);
  if (!why.empty()) std::cout << "studio: autosave not offered: " << why << "\n";
  if (!offer) {
    if (recover)
      std::cout << "studio: --recover: no autosave newer than " << controller.projectPath().string()
                << " to restore\n";
    return;
  }
  if (recover) {
    controller.recover(*offer);
    for (const StudioMessage& m : cursor.next(controller)) {
      if (m.error) throw std::runtime_error(m.text);
      std::cout << "studio: " << m.text << "\n";
    }
    return;
  }
  std::cout << "studio: " << offer->string() << " holds unsaved work newer than "
            << controller.projectPath().string() << ": start with --recover to restore it"
            << (headless ? "" : ", or answer the window's prompt")
            << " (this session's first autosave keeps it aside as " << offer->string()
            << ".declined)\n";
}

// Renders what is left of --frames (the whole of it counts the script's frames; at least one
// after the script), or until the window closes when --frames was not given; the screenshot is
// the last frame.
// A quit signal (quit_signals.h) ends the loop at once, with no screenshot (the run did not
// finish); runStudio then quits.
void runFrames(StudioHost& host, const StudioOptions& o, bool until_closed,
               const ui::StudioController& controller, MessageCursor& cursor) {
  int remaining = o.frames > 0 ? std::max(1, o.frames - host.framesRendered()) : 1;
  bool shot = false;
  while (until_closed || remaining > 0) {
    if (quitSignal()) return;
    if (!until_closed && remaining == 1 && !o.screenshot.empty()) {
      host.screenshotNextFrame(o.screenshot);
      shot = true;
      break;
    }
    if (!host.frame()) break;  // the window was closed
    printMessages(cursor, controller);
    --remaining;
  }
  if (!o.screenshot.empty() && !shot) host.screenshotNextFrame(o.screenshot);
  printMessages(cursor, controller);
  if (!o.screenshot.empty()) std::cout << "studio: wrote " << o.screenshot.string() << "\n";
}

// On the way out (normal or not): unsaved changes go to the autosave, so nothing is lost. A save
// still on its way (Ctrl+S, then quit) is written first, and its project is clean once it is.
// keep() says whether that worked (false: there were unsaved changes and their autosave failed;
// the failure is printed); the destructor does it on an exit that skipped keep().
class AutosaveOnExit {
 public:
  AutosaveOnExit(ui::StudioController& controller, MessageCursor& cursor)
      : controller_(controller), cursor_(cursor) {}
  ~AutosaveOnExit() {
    if (!done_) keep();
  }

  bool keep() {
    done_ = true;
    controller_.flushWrites();
    printMessages(cursor_, controller_);  // "saved FILE", or why not
    if (!controller_.unsaved()) return true;
    controller_.autosaveNow();
    controller_.flushWrites();
    printMessages(cursor_, controller_);
    const bool failed = controller_.lastAutosaveFailed();
    const std::string autosave = autosavePathFor(controller_.projectPath()).string();
    if (failed) {
      std::cerr << "xmogen-studio: unsaved changes were NOT kept: the autosave to " << autosave
                << " failed (above)\n";
      return false;
    }
    std::cout << "studio: unsaved changes kept in " << autosave
              << " (start with --recover to restore them)\n";
    return true;
  }

 private:
  ui::StudioController& controller_;
  MessageCursor& cursor_;
  bool done_ = false;
};

// After a quit signal: the job in flight is cancelled (a generation stops at its next sampler
// iteration; the variants it finished still become takes, and so go into the autosave), as is
// each job queued behind it when it starts; then the unsaved changes are autosaved. Returns the
// exit code, 128 + the signal, the shell's convention for a process a signal ended.
int quitOnSignal(int signal, ui::StudioController& controller, MessageCursor& cursor,
                 AutosaveOnExit& autosave) {
  const char* name = quitSignalName(signal);
  std::cout << "studio: " << name << " received: quitting as closing the window does (another "
            << name << " ends the studio at once, without the autosave)\n";
  if (controller.busy())
    std::cout << "studio: cancelling " << controller.jobLabel() << " (what it finished is kept)\n";
  std::cout.flush();
  while (controller.busy()) {
    controller.cancelJob();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  controller.waitForJobs();  // applies what the jobs finished, writes its autosave
  printMessages(cursor, controller);
  autosave.keep();
  const int code = 128 + signal;
  std::cerr << "xmogen-studio: quit on " << name << " (exit " << code << ")\n";
  return code;
}

}  // namespace

int runStudio(const StudioOptions& o) {
  if (o.bench) return runStudioBench(o);
  std::optional<StudioScript> script;  // read first: a typo fails before the model loads
  if (!o.script.empty()) script = StudioScript::load(o.script);

  // One studio per project (core/project_lock.h): a second would save over the first's takes.
  // Asked before the model loads, so the refusal is at once, and again by the controller.
  const auto refuseLocked = [&](const std::string& why) {
    throw std::runtime_error(why + " (not starting: a second studio would save over its takes)");
  };
  if (std::string holder; !ProjectLock::acquire(o.project, &holder))
    refuseLocked(openElsewhere(o.project, holder));
  ui::StudioController controller(openModel(o), o.project);
  if (!controller.lockConflict().empty()) refuseLocked(controller.lockConflict());
  MessageCursor cursor;
  openProject(controller, o.project, cursor);
  offerRecovery(controller, o.recover, o.headless || o.bench, cursor);

  std::unique_ptr<StudioHost> host;
  if (o.headless)
    host = std::make_unique<OffscreenHost>(controller, o.width, o.height);
  else
    host = std::make_unique<GlfwHost>(controller, o.width, o.height);
  AutosaveOnExit autosave(controller, cursor);
  // From here on SIGINT, SIGTERM and SIGHUP quit the way closing the window does. (Before, while
  // the model loads, they end the studio at once: nothing has changed yet.)
  installQuitSignalHandlers();
  if (script) {
    try {
      script->run(*host);  // prints the messages it causes
    } catch (const QuitSignalled& q) {
      cursor.next(controller);  // printed already
      return quitOnSignal(q.signal, controller, cursor, autosave);
    } catch (...) {
      cursor.next(controller);  // printed already: the exit's autosave must not print them again
      throw;
    }
    cursor.next(controller);
  }
  const bool until_closed = !o.headless && o.frames == 0;
  runFrames(*host, o, until_closed, controller, cursor);
  if (const int signal = quitSignal()) return quitOnSignal(signal, controller, cursor, autosave);
  return autosave.keep() ? 0 : 1;
}

}  // namespace xmogen::studio
