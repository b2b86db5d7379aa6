#include "app/studio/studio_options.h"

#include <algorithm>
#include <set>
#include <thread>

#include "core/species_table.h"

namespace xmogen::studio {

namespace {

void parseSize(const std::string& s, int* width, int* height) {
  const size_t x = s.find_first_of("xX");
  if (x == std::string::npos)
    throw UsageError("--size expects WxH (e.g. 1280x800), got '" + s + "'");
  // Each side checked as the integer option it is.
  const cli::Args w({"--size", s.substr(0, x)}, {"size"}, {});
  const cli::Args h({"--size", s.substr(x + 1)}, {"size"}, {});
  *width = static_cast<int>(w.getInt("size", 0, 64, 8192));
  *height = static_cast<int>(h.getInt("size", 0, 64, 8192));
}

}  // namespace

std::filesystem::path defaultModelDir() { return resourceDir() / "models" / "default"; }

std::filesystem::path defaultProjectPath() { return "studio_project.xmogen.json"; }

StudioOptions parseStudioOptions(const std::vector<std::string>& args) {
  static const std::set<std::string> kValues = {"model",  "project",    "threads", "frames",
                                                "script", "screenshot", "size"};
  static const std::set<std::string> kFlags = {"headless", "bench", "recover"};
  StudioOptions o;
  o.model = defaultModelDir();
  o.project = defaultProjectPath();
  o.threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) - 1);
  const cli::Args a(args, kValues, kFlags);
  if (!a.positionals().empty())
    throw UsageError("unexpected argument '" + a.positionals()[0] + "' (options start with --)");
  for (const std::string& name : kValues)
    if (a.has(name) && a.get(name).empty()) throw UsageError("option --" + name + " needs a value");
  o.help = a.help();
  o.headless = a.has("headless");
  o.bench = a.has("bench");
  o.recover = a.has("recover");
  if (a.has("model")) o.model = a.get("model");
  if (a.has("project")) o.project = a.get("project");
  o.threads = static_cast<int>(a.getInt("threads", o.threads, 1, 256));
  o.frames = static_cast<int>(a.getInt("frames", o.frames, 1, 100000000));
  if (a.has("script")) o.script = a.get("script");
  if (a.has("screenshot")) {
    o.screenshot = a.get("screenshot");
    std::string ext = o.screenshot.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (ext != ".png")
      throw UsageError("--screenshot writes a .png, got '" + o.screenshot.string() + "'");
  }
  if (a.has("size")) parseSize(a.get("size"), &o.width, &o.height);
  if (o.bench && !o.script.empty()) throw UsageError("--bench runs its own work: drop --script");
  return o;
}

std::string studioUsage() {
  return "usage: xmogen-studio [--model DIR] [--project FILE] [--threads N] [--recover]\n"
         "                     [--headless] [--frames N] [--script FILE] [--screenshot FILE.png]\n"
         "                     [--size WxH] [--bench]\n"
         "\n"
         "The xmogen authoring studio: type a prompt, pick a species, generate, scrub, mask a\n"
         "range and regenerate it, bridge two takes, export .glb/.bvh/.npy/.gif.\n"
         "\n"
         "  --model DIR          model bundle (default $XMOGEN_RESOURCE_DIR/models/default;\n"
         "                       without a loadable model the studio runs, generation is off)\n"
         "  --project FILE       project to open and save to (default\n"
         "                       ./studio_project.xmogen.json; opened when it exists)\n"
         "  --recover            restore FILE.autosave when it is newer than the project\n"
         "                       (without it the studio only says that one is there)\n"
         "  --threads N          LibTorch threads for generation (default: cores - 1, at least 1,\n"
         "                       so the UI keeps a core)\n"
         "  --headless           no window: offscreen EGL, for scripts and tests\n"
         "  --frames N           render N frames in all, then quit (headless default: 1 after\n"
         "                       the script; window default: until it is closed)\n"
         "  --script FILE        run the commands in FILE as a user would (one a line, # "
         "comments;\n"
         "                       see README, 'The studio')\n"
         "  --screenshot F.png   write the last frame as a PNG\n"
         "  --size WxH           window / framebuffer size in pixels (default 1280x800)\n"
         "  --bench              headless frame times while idle and while generating\n"
         "  --help               this text\n"
         "\n"
         "Exit codes: 0 success, 1 runtime or script error, 2 usage error; 128 + N after\n"
         "signal N (SIGINT 130, SIGTERM 143, SIGHUP 129), which quits as closing the window\n"
         "does: unsaved changes go to FILE.autosave (a second signal ends it at once).\n";
}

}  // namespace xmogen::studio
