#include "app/studio/studio_options.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <set>
#include <thread>

#include "core/species_table.h"

namespace xmogen::studio {

namespace {

long parseInt(const std::string& option, const std::string& s, long min_value, long max_value) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || errno != 0)
    throw UsageError("--" + option + " expects an integer, got '" + s + "'");
  if (v < min_value || v > max_value)
    throw UsageError("--" + option + " must be between " + std::to_string(min_value) + " and " +
                     std::to_string(max_value) + ", got " + s);
  return v;
}

void parseSize(const std::string& s, int* width, int* height) {
  const size_t x = s.find_first_of("xX");
  if (x == std::string::npos)
    throw UsageError("--size expects WxH (e.g. 1280x800), got '" + s + "'");
  *width = static_cast<int>(parseInt("size", s.substr(0, x), 64, 8192));
  *height = static_cast<int>(parseInt("size", s.substr(x + 1), 64, 8192));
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
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      o.help = true;
      continue;
    }
    if (a.rfind("--", 0) != 0 || a.size() == 2)
      throw UsageError("unexpected argument '" + a + "' (options start with --)");
    std::string name = a.substr(2), value;
    const size_t eq = name.find('=');
    const bool inline_value = eq != std::string::npos;
    if (inline_value) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    if (kFlags.count(name)) {
      if (inline_value) throw UsageError("option --" + name + " takes no value");
      if (name == "headless") o.headless = true;
      if (name == "bench") o.bench = true;
      if (name == "recover") o.recover = true;
      continue;
    }
    if (!kValues.count(name)) throw UsageError("unknown option --" + name);
    if (!inline_value) {
      if (i + 1 >= args.size()) throw UsageError("option --" + name + " needs a value");
      value = args[++i];
    }
    if (value.empty()) throw UsageError("option --" + name + " needs a value");
    if (name == "model") o.model = value;
    if (name == "project") o.project = value;
    if (name == "threads") o.threads = static_cast<int>(parseInt(name, value, 1, 256));
    if (name == "frames") o.frames = static_cast<int>(parseInt(name, value, 1, 100000000));
    if (name == "script") o.script = value;
    if (name == "screenshot") {
      o.screenshot = value;
      std::string ext = o.screenshot.extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
      if (ext != ".png") throw UsageError("--screenshot writes a .png, got '" + value + "'");
    }
    if (name == "size") parseSize(value, &o.width, &o.height);
  }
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
         "Exit codes: 0 success, 1 runtime or script error, 2 usage error.\n";
}

}  // namespace xmogen::studio
