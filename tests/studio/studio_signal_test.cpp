// xmogen-studio and the signals that end programs (app/studio/quit_signals.h): SIGTERM, SIGINT
// and SIGHUP quit it as closing the window does, so the unsaved changes go to the autosave and
// it exits 128 + the signal; a second signal of the kind ends it the default way; a signal
// ignored on entry stays ignored. The studio runs in the background here, with its output in a
// log, so the test can signal it while a script's frames-run (or wait) is going on.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "app/studio/quit_signals.h"
#include "core/project_autosave.h"
#include "core/project_file.h"
#include "rest_take_project.h"
#include "test_paths.h"

extern char** environ;

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

void writeText(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The studio started in the background with `args`, stdout and stderr into `log`, the three
// signals at their default actions whatever this process has (a test runner may ignore one).
pid_t startStudio(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv = {XMOGEN_STUDIO_EXE};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> c_argv;
  for (std::string& a : argv) c_argv.push_back(a.data());
  c_argv.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&files, STDOUT_FILENO, STDERR_FILENO);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults, none;
  sigemptyset(&defaults);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&defaults, s);
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, c_argv[0], &files, &attr, c_argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  posix_spawnattr_destroy(&attr);
  REQUIRE(error == 0);
  return pid;
}

// Waits up to `timeout_s` for `pid`; its wait status, or -1 after killing it (SIGKILL) when it
// did not end in time.
int waitFor(pid_t pid, double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (std::chrono::steady_clock::now() < until) {
    if (waitpid(pid, &status, WNOHANG) == pid) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -1;
}

// Polls until `done()` or `timeout_s` passed, or the process ended; whether done() came true.
template <typename Done>
bool pollUntil(pid_t pid, double timeout_s, Done done) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return done();  // it ended on its own
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

}  // namespace

TEST_CASE("studio: SIGTERM, SIGINT and SIGHUP quit as closing the window does, autosaving",
          "[studio][signal]") {
  for (int sig : {SIGTERM, SIGINT, SIGHUP}) {
    const std::string name = studio::quitSignalName(sig);
    INFO(name);
    const fs::path dir = test::freshTempPath("studio_signal_" + name);
    fs::create_directories(dir);
    const fs::path project = dir / "p.json";
    const fs::path marker = dir / "marker.npy";
    const fs::path log = dir / "studio.log";
    test::writeRestTakeProject(project);
    // Unsaved work (a take accepted, a prompt typed), then an export to see that the script got
    // that far, then frames that would run for hours.
    writeText(dir / "run.script", "select 1\naccept\nprompt a typed prompt nobody saved\nexport " +
                                      marker.string() + "\nwait\nframes-run 100000000\n");
    const pid_t pid = startStudio(
        {"--project", project.string(), "--threads", "1", "--model", (dir / "no_model").string(),
         "--headless", "--size", "320x240", "--script", (dir / "run.script").string()},
        log);
    const bool exported = pollUntil(pid, 120, [&] {
      std::error_code ec;
      return fs::file_size(marker, ec) > 0 && !ec;
    });
    if (!exported) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
    INFO(readText(log));
    REQUIRE(exported);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // into frames-run
    REQUIRE(kill(pid, sig) == 0);
    const int status = waitFor(pid, 60);
    const std::string output = readText(log);
    INFO(output);
    REQUIRE(status != -1);  // it quit by itself
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 128 + sig);
    CHECK_THAT(output, Catch::Contains("studio: " + name + " received: quitting"));
    CHECK_THAT(output, Catch::Contains("run.script:") &&  // line 6, or 5 if the export's job was
                           Catch::Contains(": stopped by " + name));  // not quite done

    CHECK_THAT(output,
               Catch::Contains("unsaved changes kept in " + autosavePathFor(project).string()));
    CHECK_THAT(output, Catch::Contains("xmogen-studio: quit on " + name + " (exit " +
                                       std::to_string(128 + sig) + ")"));
    // The autosave holds what was not saved; the project is as it was.
    REQUIRE(fs::exists(autosavePathFor(project)));
    const Project autosaved = loadProject(autosavePathFor(project));
    REQUIRE(autosaved.takes.size() == 1);
    CHECK(autosaved.takes[0].status == TakeStatus::kAccepted);
    REQUIRE(autosaved.draft.has_value());
    CHECK(autosaved.draft->prompt == "a typed prompt nobody saved");
    CHECK(loadProject(project).takes[0].status == TakeStatus::kNew);
    fs::remove_all(dir);
  }
}

TEST_CASE("studio: the quit handler records a signal, a second ends the process, an ignored stays",
          "[studio][signal]") {
  // In a child process: this one's handlers stay as they are.
  const auto inChild = [](auto body) {
    const pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) _exit(body());
    int status = 0;
    waitpid(pid, &status, 0);
    return status;
  };
  // The first SIGTERM is recorded (and the process goes on); the second takes the default
  // action, as the handler was reset by the first.
  int status = inChild([] {
    signal(SIGTERM, SIG_DFL);
    studio::installQuitSignalHandlers();
    if (studio::quitSignal() != 0) return 10;
    raise(SIGTERM);
    if (studio::quitSignal() != SIGTERM) return 11;
    raise(SIGTERM);
    return 12;  // not reached: the second SIGTERM ends the process
  });
  CHECK(WIFSIGNALED(status));
  CHECK((WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM));
  if (WIFEXITED(status)) FAIL("the child exited " << WEXITSTATUS(status));
  // A signal ignored on entry (nohup's SIGHUP) stays ignored.
  status = inChild([] {
    signal(SIGHUP, SIG_IGN);
    studio::installQuitSignalHandlers();
    raise(SIGHUP);
    return studio::quitSignal() == 0 ? 0 : 20;
  });
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
}

TEST_CASE("studio: SIGTERM during a generation cancels it and keeps the takes made before it",
          "[studio][signal]") {
  const fs::path model = resourceDir() / "models" / "default";
  if (!fs::exists(model / "manifest.json")) {
    WARN("SKIPPED: no shipped model at " << model.string());
    return;
  }
  const fs::path dir = test::freshTempPath("studio_signal_generate");
  fs::create_directories(dir);
  const fs::path project = dir / "p.json";
  const fs::path log = dir / "studio.log";
  // A take generated and saved, then accepted and a prompt typed (unsaved), then a second
  // generation (four variants, final quality: long enough to be running) that the signal meets
  // in its wait.
  writeText(dir / "run.script",
            "prompt a person walks\nframes 40\ngenerate\nwait\nsave\nselect 1\naccept\n"
            "prompt a typed prompt nobody saved\nquality final\nvariants 4\ngenerate\nwait\n"
            "frames-run 100000000\n");
  const pid_t pid =
      startStudio({"--project", project.string(), "--threads", "1", "--model", model.string(),
                   "--headless", "--size", "320x240", "--script", (dir / "run.script").string()},
                  log);
  const bool saved = pollUntil(pid, 240, [&] {
    return readText(log).find("studio: saved " + project.string()) != std::string::npos;
  });
  if (!saved) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  INFO(readText(log));
  REQUIRE(saved);
  REQUIRE(kill(pid, SIGTERM) == 0);
  const int status = waitFor(pid, 120);
  const std::string output = readText(log);
  INFO(output);
  REQUIRE(status != -1);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 128 + SIGTERM);
  // The signal is seen at the second wait's first frame, the generation then still running
  // (unless this machine made four final-quality takes in the moment between).
  CHECK_THAT(output, Catch::Contains("run.script:12: wait: stopped by SIGTERM"));
  if (output.find("studio: cancelling generate") == std::string::npos)
    WARN("the second generation had finished before the signal was seen");
  CHECK_THAT(output, Catch::Contains("xmogen-studio: quit on SIGTERM (exit 143)"));
  REQUIRE(fs::exists(autosavePathFor(project)));
  const Project autosaved = loadProject(autosavePathFor(project));
  REQUIRE(autosaved.takes.size() >= 1);  // and whatever variants the cancelled job finished
  CHECK(autosaved.takes[0].status == TakeStatus::kAccepted);
  REQUIRE(autosaved.draft.has_value());
  CHECK(autosaved.draft->prompt == "a typed prompt nobody saved");
  CHECK(autosaved.draft->variants == 4);
  CHECK(loadProject(project).takes.size() == 1);
  CHECK(loadProject(project).takes[0].status == TakeStatus::kNew);
  fs::remove_all(dir);
}
