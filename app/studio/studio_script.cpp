#include "app/studio/studio_script.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "app/studio/quit_signals.h"
#include "app/studio/studio_messages.h"
#include "core/number_text.h"
#include "core/studio_project.h"
#include "core/utf8_text.h"
#include "ui/key_codes.h"

namespace xmogen::studio {

namespace {

namespace fs = std::filesystem;

// `export PATH no-mesh`: the Export panel's "bone mesh" box unticked (a .glb of the armature
// alone).
constexpr const char* kNoMeshWord = "no-mesh";
constexpr const char* kReplaceWord = "replace";  // save PATH replace: over another project

// What each command takes: a count of arguments, or free text (a prompt, a species name).
struct Spec {
  int min_args = 0, max_args = 0;
  bool text = false;  // needs non-empty free text (`rest`)
  const char* usage = "";
};

const std::map<std::string, Spec>& specs() {
  static const std::map<std::string, Spec> k = {
      {"prompt", {0, 1000, true, "prompt TEXT"}},
      {"species", {0, 1000, true, "species NAME"}},
      {"frames", {1, 1, false, "frames N"}},
      {"seed", {1, 1, false, "seed S"}},
      {"quality", {1, 1, false, "quality draft|final"}},
      {"variants", {1, 1, false, "variants K"}},
      {"guidance", {1, 1, false, "guidance W"}},
      {"generate", {0, 0, false, "generate"}},
      {"wait", {0, 0, false, "wait"}},
      {"play", {0, 0, false, "play"}},
      {"pause", {0, 0, false, "pause"}},
      {"scrub", {1, 1, false, "scrub FRAME"}},
      {"step", {1, 1, false, "step N"}},
      {"mask", {2, 2, false, "mask BEGIN END"}},
      {"unmask", {0, 0, false, "unmask"}},
      {"regenerate", {0, 1000, true, "regenerate PROMPT"}},
      {"transition", {3, 1000, false, "transition TAKE_A TAKE_B BRIDGE_FRAMES [PROMPT]"}},
      {"select", {1, 1, false, "select TAKE_ID"}},
      {"accept", {0, 0, false, "accept"}},
      {"reject", {0, 0, false, "reject"}},
      {"delete", {0, 0, false, "delete"}},
      {"rename", {0, 1000, true, "rename NAME"}},
      {"undo", {0, 0, false, "undo"}},
      {"redo", {0, 0, false, "redo"}},
      {"export", {1, 3, false, "export PATH [FPS] [no-mesh]"}},
      {"save", {0, 2, false, "save [PATH [replace]]"}},
      {"open", {1, 1, false, "open PATH"}},
      {"invent", {0, 1000, true, "invent NAME"}},
      {"save-bones", {1, 1, false, "save-bones PATH"}},
      {"load-bones", {1, 1, false, "load-bones PATH"}},
      {"use-invent", {0, 0, false, "use-invent"}},
      {"use-take-skeleton", {0, 0, false, "use-take-skeleton"}},
      {"frames-run", {1, 1, false, "frames-run N"}},
      {"key", {1, 1, false, "key [CTRL+][SHIFT+]KEY"}},
      {"expect-takes", {1, 1, false, "expect-takes N"}},
      {"expect-file", {1, 1, false, "expect-file PATH"}},
  };
  return k;
}

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// Splits on blanks; "double quotes" keep blanks inside a token. False for an unclosed quote.
bool tokenize(const std::string& s, std::vector<std::string>* out) {
  std::string cur;
  bool in_token = false, quoted = false;
  for (char c : s) {
    if (quoted) {
      if (c == '"')
        quoted = false;
      else
        cur += c;
    } else if (c == '"') {
      quoted = in_token = true;
    } else if (c == ' ' || c == '\t') {
      if (in_token) out->push_back(cur);
      cur.clear();
      in_token = false;
    } else {
      cur += c;
      in_token = true;
    }
  }
  if (in_token) out->push_back(cur);
  return !quoted;
}

bool toLong(const std::string& s, long* v) {
  const std::optional<long long> n = parseWholeNumber(s);
  if (n) *v = static_cast<long>(*n);
  return n.has_value();
}

// Finite only: "inf" once passed the load check and reached the sampler as the guidance.
bool parseDouble(const std::string& s, double* v) {
  const std::optional<double> n = parseFiniteNumber(s);
  if (n) *v = *n;
  return n.has_value();
}

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::toupper(c); });
  return s;
}

// Executes one script on one host; keeps the state between commands.
class Runner {
 public:
  Runner(const StudioScript& script, StudioHost& host) : script_(script), host_(host) {}

  void run() {
    messages_.next(ctl());  // what came before the script was printed already
    // The panels as the studio opened them are what the file holds, not a change.
    host_.ui().showDraftOfDocument();
    host_.ui().reportFieldsToDraft();
    for (const ScriptCommand& c : script_.commands()) {
      execute(c);
      host_.ui().reportFieldsToDraft();  // a field set by `prompt`, `species`, ... is typed work
      drainMessages(c);
    }
    // The implicit wait: jobs queued by the last commands finish before the studio quits
    // (their errors are the last command's).
    ScriptCommand end;
    end.line = script_.commands().empty() ? 0 : script_.commands().back().line;
    end.name = "wait";
    wait(end);
    drainMessages(end);
  }

 private:
  ui::StudioController& ctl() { return host_.ui().controller(); }

  [[noreturn]] void fail(const ScriptCommand& c, const std::string& what) const {
    throw ScriptError(script_.source() + ":" + std::to_string(c.line) + ": " + what);
  }

  long integer(const ScriptCommand& c, size_t i, long min_value, long max_value) const {
    long v = 0;
    if (!toLong(c.args[i], &v)) fail(c, c.name + ": expected an integer, got '" + c.args[i] + "'");
    if (v < min_value || v > max_value)
      fail(c, c.name + ": " + c.args[i] + " is outside " + std::to_string(min_value) + ".." +
                  std::to_string(max_value));
    return v;
  }

  const Take& selected(const ScriptCommand& c) {
    const Take* t = ctl().selectedTake();
    if (!t) fail(c, c.name + ": no take is selected (generate or select one first)");
    return *t;
  }

  void drainMessages(const ScriptCommand& c) {
    for (const StudioMessage& m : messages_.next(ctl())) {
      std::cout << "studio: " << m.text << "\n";
      if (m.error) {
        std::cout.flush();
        fail(c, m.text);
      }
    }
    std::cout.flush();
  }

  // Every frame the script renders (frames-run, wait, the implicit wait at the end) first looks
  // for a quit signal (app/studio/quit_signals.h): then the script stops there, with what the
  // controller said so far printed, and the studio quits as closing the window does.
  void frame(const ScriptCommand& c) {
    if (const int signal = quitSignal()) {
      for (const StudioMessage& m : messages_.next(ctl()))
        std::cout << "studio: " << m.text << "\n";
      std::cout << "studio: " << script_.source() << ":" << c.line << ": " << c.name
                << ": stopped by " << quitSignalName(signal) << "\n";
      std::cout.flush();
      throw QuitSignalled{signal};
    }
    if (!host_.frame()) fail(c, c.name + ": the window was closed");
  }

  void wait(const ScriptCommand& c) {
    while (ctl().busy()) frame(c);
    ctl().waitForJobs();
    if (invent_pending_) {
      invent_pending_ = false;
      if (!ctl().speciesPreviewError().empty()) fail(c, "invent: " + ctl().speciesPreviewError());
    }
  }

  void execute(const ScriptCommand& c) {
    ui::StudioUi& ui = host_.ui();
    ui::GenerateRequest& r = ui.request();
    const std::string& n = c.name;
    if (n == "prompt") {
      r.prompt = c.rest;
    } else if (n == "species") {
      r.species = c.rest;
      r.bones.reset();  // as a pick in the list: the species' typical member
    } else if (n == "frames") {
      r.frames = static_cast<int>(integer(c, 0, 0, 100000));
    } else if (n == "seed") {
      r.seed = static_cast<uint64_t>(integer(c, 0, 0, 1L << 53));
    } else if (n == "quality") {
      // Checked at load.
      r.quality = c.args[0] == "final" ? ui::QualityPreset::kFinal : ui::QualityPreset::kDraft;
    } else if (n == "variants") {
      r.variants = static_cast<int>(integer(c, 0, 1, kMaxVariants));
    } else if (n == "guidance") {
      parseDouble(c.args[0], &r.guidance);  // checked at load
    } else if (n == "generate") {
      ctl().generate(r);
    } else if (n == "wait") {
      wait(c);
    } else if (n == "play") {
      ctl().playback.play();
    } else if (n == "pause") {
      ctl().playback.pause();
    } else if (n == "scrub") {
      selected(c);
      ctl().playback.seekFrame(static_cast<int>(integer(c, 0, 0, 100000000)));
    } else if (n == "step") {
      selected(c);
      ctl().playback.stepFrames(static_cast<int>(integer(c, 0, -100000000, 100000000)));
    } else if (n == "mask") {
      const Take& t = selected(c);
      const int b = static_cast<int>(integer(c, 0, 0, 100000000));
      const int e = static_cast<int>(integer(c, 1, 0, 100000000));
      if (!(b < e && e <= t.frames()))
        fail(c, "mask: " + std::to_string(b) + " " + std::to_string(e) +
                    " is not a range of take " + std::to_string(t.id) + "'s frames (0 <= BEGIN < " +
                    "END <= " + std::to_string(t.frames()) + ")");
      ctl().setMask(t.id, FrameSpan{b, e});
    } else if (n == "unmask") {
      ctl().clearMask();
    } else if (n == "regenerate") {
      ctl().regenerateMask(c.rest, r.seed, r.quality);
    } else if (n == "transition") {
      const int a = static_cast<int>(integer(c, 0, 1, 1L << 30));
      const int b = static_cast<int>(integer(c, 1, 1, 1L << 30));
      const int bridge = static_cast<int>(integer(c, 2, 1, 100000));
      std::string prompt;
      for (size_t i = 3; i < c.args.size(); ++i) prompt += (i > 3 ? " " : "") + c.args[i];
      ctl().transition(a, b, bridge, prompt, r.seed, r.quality);
    } else if (n == "select") {
      const int id = static_cast<int>(integer(c, 0, 1, 1L << 30));
      if (!ctl().project().find(id)) fail(c, "select: there is no take " + std::to_string(id));
      ctl().selectTake(id);
    } else if (n == "accept" || n == "reject") {
      ctl().setStatus(selected(c).id,
                      n == "accept" ? TakeStatus::kAccepted : TakeStatus::kRejected);
    } else if (n == "delete") {
      if (!ctl().deleteTake(selected(c).id)) fail(c, ctl().messages().back());
    } else if (n == "rename") {
      if (!ctl().renameTake(selected(c).id, c.rest)) fail(c, ctl().messages().back());
    } else if (n == "undo") {
      // While a generation is on its way the controller refuses (and says why): the script's
      // own line is then that refusal, not "nothing to undo".
      const std::string job = ctl().takeJobPending();
      if (!ctl().undo())
        fail(c, job.empty() ? "undo: there is nothing to undo"
                            : "undo: a " + job + " job is running; wait for it first");
    } else if (n == "redo") {
      const std::string job = ctl().takeJobPending();
      if (!ctl().redo())
        fail(c, job.empty() ? "redo: there is nothing to redo"
                            : "redo: a " + job + " job is running; wait for it first");
    } else if (n == "export") {
      const Take& t = selected(c);
      double fps = 30;
      bool bone_mesh = true;
      for (size_t i = 1; i < c.args.size(); ++i)  // checked at load
        if (c.args[i] == kNoMeshWord)
          bone_mesh = false;
        else
          parseDouble(c.args[i], &fps);
      const fs::path path = c.args[0];
      std::error_code ec;
      if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
      ctl().exportTake(t.id, path, fps, std::nullopt, bone_mesh);
    } else if (n == "save") {
      // Onto another existing project only with "replace" (checked at load), as the window's
      // "Replace the file?" prompt asks.
      if (c.args.empty())
        ctl().save();
      else
        ctl().saveAs(c.args[0], /*replace_other=*/c.args.size() == 2);
      ctl().flushWrites();  // the next command sees the file (and "saved" or why not is said)
    } else if (n == "open") {
      ctl().open(c.args[0]);
      ui.showDraftOfDocument();  // the file's prompt and species, before the next line's own
    } else if (n == "invent") {
      ui.inventName() = c.rest;
      ctl().previewSpecies(c.rest, 0, 0.0);
      invent_pending_ = true;
    } else if (n == "save-bones") {
      if (!ctl().speciesPreview()) fail(c, "save-bones: invent a species first");
      ui.bonesPath() = c.args[0];
      if (!ctl().savePreviewBones(c.args[0])) fail(c, ctl().messages().back());
    } else if (n == "load-bones") {
      ui.bonesPath() = c.args[0];
      const std::string species = ctl().loadPreviewBones(c.args[0]);
      if (species.empty()) fail(c, "load-bones: " + ctl().speciesPreviewError());
      ui.inventName() = species;
      invent_pending_ = true;  // the file's species may be previewed first, in the background
    } else if (n == "use-invent") {
      if (!ctl().speciesPreview()) fail(c, "use-invent: invent a species first (and wait)");
      ui.useSpeciesPreview();
    } else if (n == "use-take-skeleton") {
      selected(c);
      if (!ui.useTakeSkeleton())
        fail(c, "use-take-skeleton: the selected take names no species (an import?)");
    } else if (n == "frames-run") {
      const long count = integer(c, 0, 0, 100000000);
      for (long i = 0; i < count; ++i) frame(c);
    } else if (n == "key") {
      int key = 0;
      bool ctrl = false, shift = false;
      parseKeyChord(c.args[0], &key, &ctrl, &shift);  // checked at load
      if (!host_.press(key, ctrl, shift))
        fail(c, "key: only with --headless (the window takes the keyboard's own keys)");
    } else if (n == "expect-takes") {
      const long want = integer(c, 0, 0, 1L << 30);
      const size_t have = ctl().project().takes.size();
      if (static_cast<long>(have) != want)
        fail(c, "expect-takes: the project has " + std::to_string(have) + " take(s), expected " +
                    std::to_string(want));
    } else if (n == "expect-file") {
      std::error_code ec;
      const auto size = fs::file_size(c.args[0], ec);
      if (ec) fail(c, "expect-file: " + c.args[0] + " does not exist");
      if (size == 0) fail(c, "expect-file: " + c.args[0] + " is empty");
    }
  }

  const StudioScript& script_;
  StudioHost& host_;
  MessageCursor messages_;
  bool invent_pending_ = false;
};

}  // namespace

bool parseKeyChord(const std::string& chord, int* glfw_key, bool* ctrl, bool* shift) {
  *ctrl = *shift = false;
  std::string s = upper(chord);
  for (;;) {
    if (s.rfind("CTRL+", 0) == 0) {
      *ctrl = true;
      s = s.substr(5);
    } else if (s.rfind("SHIFT+", 0) == 0) {
      *shift = true;
      s = s.substr(6);
    } else {
      break;
    }
  }
  // GLFW: letters and digits are their ASCII upper-case codes.
  if (s.size() == 1 && ((s[0] >= 'A' && s[0] <= 'Z') || (s[0] >= '0' && s[0] <= '9'))) {
    *glfw_key = s[0];
    return true;
  }
  namespace k = ui::keys;
  static const std::map<std::string, int> kNamed = {{"SPACE", k::kSpace},
                                                    {"ENTER", k::kEnter},
                                                    {"RETURN", k::kEnter},
                                                    {"ESCAPE", k::kEscape},
                                                    {"ESC", k::kEscape},
                                                    {"TAB", k::kTab},
                                                    {"BACKSPACE", k::kBackspace},
                                                    {"DELETE", k::kDelete},
                                                    {"DEL", k::kDelete},
                                                    {"INSERT", k::kInsert},
                                                    {"LEFT", k::kLeft},
                                                    {"RIGHT", k::kRight},
                                                    {"UP", k::kUp},
                                                    {"DOWN", k::kDown},
                                                    {"HOME", k::kHome},
                                                    {"END", k::kEnd},
                                                    {"PAGEUP", k::kPageUp},
                                                    {"PAGEDOWN", k::kPageDown},
                                                    {"KPENTER", k::kKeypadEnter}};
  const auto it = kNamed.find(s);
  if (it == kNamed.end()) return false;
  *glfw_key = it->second;
  return true;
}

StudioScript StudioScript::load(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in || fs::is_directory(file))
    throw ScriptError(file.string() + ": cannot read the script (no such file?)");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), file.string());
}

StudioScript StudioScript::parse(const std::string& text, const std::string& source) {
  StudioScript script;
  script.source_ = source;
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  auto fail = [&](const std::string& what) {
    throw ScriptError(source + ":" + std::to_string(line) + ": " + what);
  };
  while (std::getline(in, raw)) {
    ++line;
    const size_t hash = raw.find('#');
    const std::string body = trim(hash == std::string::npos ? raw : raw.substr(0, hash));
    if (body.empty()) continue;
    // A prompt or a name typed into the panels is UTF-8 (the project file holds nothing else):
    // a script saved in another encoding is refused here, not at the first save.
    if (const size_t bad = invalidUtf8Offset(body); bad != std::string_view::npos)
      fail("not valid UTF-8 (byte " + std::to_string(bad) + " of the line; save the script as " +
           "UTF-8)");
    ScriptCommand c;
    c.line = line;
    const size_t space = body.find_first_of(" \t");
    c.name = body.substr(0, space);
    c.rest = space == std::string::npos ? "" : trim(body.substr(space));
    if (!tokenize(c.rest, &c.args)) fail(c.name + ": unclosed \" quote");
    const auto spec = specs().find(c.name);
    if (spec == specs().end()) fail("unknown command '" + c.name + "'");
    const Spec& s = spec->second;
    if (s.text) {
      if (c.rest.size() >= 2 && c.rest.front() == '"' && c.rest.back() == '"')
        c.rest = c.rest.substr(1, c.rest.size() - 2);
      if (trim(c.rest).empty()) fail(c.name + ": missing text (usage: " + s.usage + ")");
    } else if (static_cast<int>(c.args.size()) < s.min_args ||
               static_cast<int>(c.args.size()) > s.max_args) {
      fail(c.name + ": wrong number of arguments (usage: " + s.usage + ")");
    }
    // Arguments whose form does not depend on the project are checked now.
    long v = 0;
    double d = 0;
    if (c.name == "quality" && c.args[0] != "draft" && c.args[0] != "final")
      fail("quality: expected draft or final, got '" + c.args[0] + "'");
    if (c.name == "guidance" && !parseDouble(c.args[0], &d))
      fail("guidance: expected a finite number, got '" + c.args[0] + "'");
    if (c.name == "export") {
      // After the path: at most one FPS and at most one "no-mesh", in either order.
      int fps_given = 0, no_mesh_given = 0;
      for (size_t i = 1; i < c.args.size(); ++i) {
        if (c.args[i] == kNoMeshWord) {
          ++no_mesh_given;
        } else if (!(parseDouble(c.args[i], &d) && d > 0 && d <= 1000)) {
          fail("export: expected FPS, a number in (0, 1000], or no-mesh, got '" + c.args[i] + "'");
        } else {
          ++fps_given;
        }
      }
      if (fps_given > 1 || no_mesh_given > 1)
        fail("export: FPS and no-mesh may each be given once (usage: " + std::string(s.usage) +
             ")");
    }
    if (c.name == "save" && c.args.size() == 2 && c.args[1] != kReplaceWord)
      fail("save: expected 'replace' after the path, got '" + c.args[1] +
           "' (usage: " + std::string(s.usage) + ")");
    if (c.name == "key") {
      int key = 0;
      bool ctrl = false, shift = false;
      if (!parseKeyChord(c.args[0], &key, &ctrl, &shift))
        fail("key: unknown key '" + c.args[0] + "' (e.g. CTRL+Z, SPACE, LEFT, SHIFT+ENTER)");
    }
    for (const char* numeric : {"frames", "seed", "variants", "scrub", "step", "mask", "select",
                                "frames-run", "expect-takes"})
      if (c.name == numeric)
        for (const std::string& a : c.args)
          if (!toLong(a, &v)) fail(c.name + ": expected an integer, got '" + a + "'");
    if (c.name == "transition")
      for (size_t i = 0; i < 3; ++i)
        if (!toLong(c.args[i], &v))
          fail("transition: expected an integer, got '" + c.args[i] + "'");
    script.commands_.push_back(std::move(c));
  }
  return script;
}

void StudioScript::run(StudioHost& host) const { Runner(*this, host).run(); }

}  // namespace xmogen::studio
