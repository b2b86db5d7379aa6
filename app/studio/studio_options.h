// xmogen-studio's command line: what to open, how to run (window, --headless, --bench) and what
// to drive it with (--script). Parsing is separate from running so the options are checked before
// a model or a window is opened.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli/args.h"

namespace xmogen::studio {

// Anything the user typed wrong; main prints it with a hint and exits 2 (the CLI's, whose
// parser the studio shares).
using UsageError = cli::UsageError;

struct StudioOptions {
  std::filesystem::path model;    // model bundle folder (default: the shipped one)
  std::filesystem::path project;  // where Ctrl+S saves; opened at start when it exists
  int threads = 1;                // LibTorch threads for generation (default: cores - 1, >= 1)
  bool headless = false;          // offscreen (EGL), no window
  bool bench = false;             // frame-time benchmark (headless)
  bool recover = false;           // restore the autosave offered at start
  bool help = false;
  int frames = 0;  // frames to render in all (0: not given; the window then runs until closed)
  std::filesystem::path script;      // commands to run (empty: none)
  std::filesystem::path screenshot;  // PNG of the last frame (empty: none)
  int width = 1280, height = 800;    // window or offscreen framebuffer, pixels
};

// The shipped bundle: $XMOGEN_RESOURCE_DIR (or the build's resource folder)/models/default.
std::filesystem::path defaultModelDir();
// "studio_project.xmogen.json" in the current directory.
std::filesystem::path defaultProjectPath();

// argv without the program name. Throws UsageError naming the option for an unknown option, a
// missing value or a value out of range.
StudioOptions parseStudioOptions(const std::vector<std::string>& args);

std::string studioUsage();

}  // namespace xmogen::studio
