// The studio app's pieces without a window or a model: the option parser, the script parser and
// runner (on a host that only ticks the controller), key chords, the controller's message
// cursor and the bench's percentiles.
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "app/studio/frame_stats.h"
#include "app/studio/studio_messages.h"
#include "app/studio/studio_options.h"
#include "app/studio/studio_script.h"
#include "core/bones_file.h"
#include "core/project_file.h"
#include "core/species_table.h"
#include "test_paths.h"
#include "ui/key_codes.h"

using namespace xmogen;
using namespace xmogen::studio;
namespace fs = std::filesystem;

namespace {

// Runs scripts on the controller alone: a frame is a tick, keys are refused (as the window does).
class TickHost final : public StudioHost {
 public:
  explicit TickHost(ui::StudioController& controller) : ui_(controller) {}
  ui::StudioUi& ui() override { return ui_; }
  bool frame() override {
    ui_.controller().tick(1.0 / 60);
    ++frames_;
    return true;
  }
  bool press(int, bool, bool) override { return false; }
  void screenshotNextFrame(const fs::path&) override { frame(); }
  int framesRendered() const override { return frames_; }

 private:
  ui::StudioUi ui_;
  int frames_ = 0;
};

std::string errorOf(const std::string& text) {
  try {
    StudioScript::parse(text, "t.script");
  } catch (const ScriptError& e) {
    return e.what();
  }
  return "";
}

std::string usageErrorOf(const std::vector<std::string>& args) {
  try {
    parseStudioOptions(args);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("studio options: defaults, values, and usage errors naming the option", "[studio]") {
  const StudioOptions d = parseStudioOptions({});
  CHECK(d.model == defaultModelDir());
  CHECK(d.project == defaultProjectPath());
  CHECK(d.threads >= 1);
  CHECK(d.width == 1280);
  CHECK(d.height == 800);
  CHECK(d.frames == 0);
  CHECK_FALSE(d.headless);
  CHECK(d.script.empty());

  const StudioOptions o =
      parseStudioOptions({"--headless", "--frames=12", "--size", "640x480", "--threads", "3",
                          "--script", "a.script", "--screenshot", "s.PNG", "--recover"});
  CHECK(o.headless);
  CHECK(o.recover);
  CHECK(o.frames == 12);
  CHECK(o.width == 640);
  CHECK(o.height == 480);
  CHECK(o.threads == 3);
  CHECK(o.script == "a.script");
  CHECK(o.screenshot == "s.PNG");
  CHECK(parseStudioOptions({"-h"}).help);

  CHECK(usageErrorOf({"--nope"}) == "unknown option --nope");
  CHECK(usageErrorOf({"--model"}) == "option --model needs a value");
  CHECK(usageErrorOf({"--headless=1"}) == "option --headless takes no value");
  CHECK(usageErrorOf({"--threads", "0"}) == "--threads must be between 1 and 256, got 0");
  CHECK(usageErrorOf({"--frames", "2x"}) == "--frames expects an integer, got '2x'");
  CHECK(usageErrorOf({"--size", "10x10"}) == "--size must be between 64 and 8192, got 10");
  CHECK(usageErrorOf({"walk.json"}).find("unexpected argument 'walk.json'") == 0);
  CHECK(usageErrorOf({"--bench", "--script", "a"}).find("--bench") == 0);
}

TEST_CASE("studio script: parsing keeps lines, strips comments, checks every command", "[studio]") {
  const StudioScript s = StudioScript::parse(
      "# a comment\n"
      "\n"
      "prompt a tiger walks  # the prompt\n"
      "species \"snow leopard\"\n"
      "export \"out dir/a.glb\" 24\n"
      "  generate\t\n"
      "key ctrl+shift+z\n",
      "t.script");
  REQUIRE(s.commands().size() == 5);
  CHECK(s.commands()[0].line == 3);
  CHECK(s.commands()[0].rest == "a tiger walks");
  CHECK(s.commands()[1].rest == "snow leopard");
  CHECK(s.commands()[2].args == std::vector<std::string>{"out dir/a.glb", "24"});
  CHECK(s.commands()[3].name == "generate");
  CHECK(s.commands()[3].line == 6);

  CHECK(errorOf("wait\n\ngenrate\n") == "t.script:3: unknown command 'genrate'");
  CHECK(errorOf("mask 1\n") ==
        "t.script:1: mask: wrong number of arguments (usage: mask BEGIN END)");
  CHECK(errorOf("prompt   # nothing\n") == "t.script:1: prompt: missing text (usage: prompt TEXT)");
  CHECK(errorOf("frames ten\n") == "t.script:1: frames: expected an integer, got 'ten'");
  CHECK(errorOf("quality best\n") == "t.script:1: quality: expected draft or final, got 'best'");
  CHECK(errorOf("export a.glb 0\n") ==
        "t.script:1: export: expected FPS, a number in (0, 1000], or no-mesh, got '0'");
  CHECK(errorOf("export a.glb 24 30\n").find("t.script:1: export: FPS and no-mesh may each") == 0);
  CHECK(errorOf("export a.glb no-mesh no-mesh\n").find("t.script:1: export: FPS and no-mesh") == 0);
  for (const char* ok :
       {"export a.glb no-mesh\n", "export a.glb 24 no-mesh\n", "export a.glb no-mesh 24\n"})
    CHECK(StudioScript::parse(ok, "t.script").commands().size() == 1);
  CHECK(errorOf("guidance inf\n") == "t.script:1: guidance: expected a finite number, got 'inf'");
  CHECK(errorOf("transition 1 two 10\n") ==
        "t.script:1: transition: expected an integer, got 'two'");
  CHECK(errorOf("key HYPER+Q\n").find("t.script:1: key: unknown key 'HYPER+Q'") == 0);
  CHECK(errorOf("save \"a.json\n") == "t.script:1: save: unclosed \" quote");
  // A script saved as Latin-1: refused at its line, not at the first save of the project.
  CHECK(errorOf("wait\nprompt caf\xe9\n").find("t.script:2: not valid UTF-8 (byte 10") == 0);
  CHECK(StudioScript::parse("prompt caf\xc3\xa9\n", "t.script").commands()[0].rest ==
        "caf\xc3\xa9");

  const fs::path absent = test::freshTempPath("studio_absent_script") / "x.script";
  try {
    StudioScript::load(absent);
    FAIL("loaded a missing script");
  } catch (const ScriptError& e) {
    CHECK_THAT(e.what(), Catch::Contains(absent.string()));
  }
}

TEST_CASE("studio script: key chords are GLFW codes", "[studio]") {
  int key = 0;
  bool ctrl = false, shift = false;
  REQUIRE(parseKeyChord("CTRL+Z", &key, &ctrl, &shift));
  CHECK(key == ui::keys::kZ);
  CHECK(ctrl);
  CHECK_FALSE(shift);
  REQUIRE(parseKeyChord("shift+ctrl+s", &key, &ctrl, &shift));
  CHECK(key == ui::keys::kS);
  CHECK((ctrl && shift));
  REQUIRE(parseKeyChord("space", &key, &ctrl, &shift));
  CHECK(key == ui::keys::kSpace);
  CHECK_FALSE((ctrl || shift));
  REQUIRE(parseKeyChord("7", &key, &ctrl, &shift));
  CHECK(key == '7');
  REQUIRE(parseKeyChord("SHIFT+LEFT", &key, &ctrl, &shift));
  CHECK(key == ui::keys::kLeft);
  CHECK_FALSE(parseKeyChord("F13", &key, &ctrl, &shift));
  CHECK_FALSE(parseKeyChord("CTRL+", &key, &ctrl, &shift));
}

TEST_CASE("studio script: runs on the controller and fails naming the line", "[studio]") {
  const fs::path dir = test::freshTempPath("studio_script_run");
  fs::create_directories(dir);
  ui::StudioController controller(nullptr, dir / "p.xmogen.json");
  TickHost host(controller);
  const auto run = [&](const std::string& text) -> std::string {
    try {
      StudioScript::parse(text, "r.script").run(host);
    } catch (const ScriptError& e) {
      return e.what();
    }
    return "";
  };

  // The prompt panel's fields, as typing them would set them.
  CHECK(run("prompt a dog trots\nspecies dog_labrador\nframes 48\nseed 9\nquality final\n"
            "variants 2\nguidance 2.5\nframes-run 3\nexpect-takes 0\n") == "");
  const ui::GenerateRequest& r = host.ui().request();
  CHECK(r.prompt == "a dog trots");
  CHECK(r.species == "dog_labrador");
  CHECK(r.frames == 48);
  CHECK(r.seed == 9);
  CHECK(r.quality == ui::QualityPreset::kFinal);
  CHECK(r.variants == 2);
  CHECK(r.guidance == 2.5);
  CHECK(host.framesRendered() == 3);

  CHECK(run("frames-run 1\nexpect-takes 1\n") ==
        "r.script:2: expect-takes: the project has 0 take(s), expected 1");
  CHECK(run("scrub 3\n") ==
        "r.script:1: scrub: no take is selected (generate or select one first)");
  CHECK(run("redo\n") == "r.script:1: redo: there is nothing to redo");
  CHECK(run("select 4\n") == "r.script:1: select: there is no take 4");
  CHECK(run("key SPACE\n").find("r.script:1: key: only with --headless") == 0);
  CHECK(
      run("expect-file " + (dir / "none.glb").string() + "\n").find("r.script:1: expect-file: ") ==
      0);
  // The controller's own refusals fail the line that caused them.
  CHECK(run("prompt a cat sits\ngenerate\n") ==
        "r.script:2: generate: no model is loaded "
        "(start with --model DIR)");
  CHECK(run("invent okapi\nwait\n") ==
        "r.script:2: invent: no model is loaded: Invent needs "
        "the CGAE");
  CHECK(run("open " + (dir / "absent.json").string() + "\n").find("r.script:1: open: ") == 0);
  // Invent's bones files and skeletons: each refusal names the line and what is missing.
  CHECK(run("save-bones " + (dir / "b.json").string() + "\n") ==
        "r.script:1: save-bones: invent a species first");
  CHECK_FALSE(fs::exists(dir / "b.json"));
  CHECK_THAT(run("load-bones " + (dir / "absent.json").string() + "\n"),
             Catch::StartsWith("r.script:1: load-bones: " + (dir / "absent.json").string() +
                               ": cannot open"));
  const BoneLengths okapi_rig = builtinSpecies().find("giraffe")->bones;
  writeBonesFile(dir / "okapi.bones.json", "okapi", okapi_rig);
  CHECK(run("load-bones " + (dir / "okapi.bones.json").string() + "\n") ==
        "r.script:1: load-bones: no model is loaded: Invent needs the CGAE");
  CHECK(run("use-invent\n") == "r.script:1: use-invent: invent a species first (and wait)");
  CHECK(run("use-take-skeleton\n") ==
        "r.script:1: use-take-skeleton: no take is selected (generate or select one first)");
  // Saving an empty project works (and is what a user's Ctrl+S would write).
  CHECK(run("save\nexpect-file " + (dir / "p.xmogen.json").string() + "\n") == "");
  // `open` shows the file's draft in the fields at once, so the script's next lines set their
  // own over it (and a later frame does not bring the file's back).
  {
    Project drafted;
    drafted.draft = ProjectDraft{};
    drafted.draft->prompt = "a lynx stalks";
    drafted.draft->species = "lynx";
    saveProject(dir / "drafted.json", drafted);
    CHECK(run("open " + (dir / "drafted.json").string() + "\n") == "");
    CHECK(host.ui().request().prompt == "a lynx stalks");
    CHECK(host.ui().request().species == "lynx");
    CHECK(run("open " + (dir / "drafted.json").string() + "\nprompt a lynx sits\nframes-run 2\n") ==
          "");
    CHECK(host.ui().request().prompt == "a lynx sits");
  }
  fs::remove_all(dir);
}

TEST_CASE("studio messages: new ones since the last look, errors as they were said", "[studio]") {
  ui::StudioController controller(nullptr, "unused.xmogen.json");
  MessageCursor cursor;
  const auto texts = [](const std::vector<StudioMessage>& ms) {
    std::vector<std::string> out;
    for (const StudioMessage& m : ms) out.push_back(m.text);
    return out;
  };
  CHECK(cursor.next(controller).empty());
  controller.say("generated 1 take(s) of tiger");
  controller.sayError("export: cannot write out/a.glb");
  // A success whose file name holds "LABEL: " is still a success.
  controller.say("saved take two: final.json");
  const auto first = cursor.next(controller);
  CHECK(texts(first) == std::vector<std::string>{"generated 1 take(s) of tiger",
                                                 "export: cannot write out/a.glb",
                                                 "saved take two: final.json"});
  REQUIRE(first.size() == 3);
  CHECK_FALSE(first[0].error);
  CHECK(first[1].error);
  CHECK_FALSE(first[2].error);
  CHECK(cursor.next(controller).empty());
  // Past the controller's cap old messages go; the cursor still returns exactly the new ones,
  // each with its own severity.
  for (int i = 0; i < 300; ++i) {
    if (i % 2)
      controller.sayError("m" + std::to_string(i));
    else
      controller.say("m" + std::to_string(i));
  }
  const auto batch = cursor.next(controller);
  REQUIRE_FALSE(batch.empty());
  CHECK(batch.back().text == "m299");
  CHECK(batch.back().error);
  CHECK_FALSE(batch[batch.size() - 2].error);
  controller.say("last");
  CHECK(texts(cursor.next(controller)) == std::vector<std::string>{"last"});
}

TEST_CASE("studio bench: nearest-rank frame-time percentiles", "[studio]") {
  CHECK(frameTimeStats({}).frames == 0);
  std::vector<double> ms;
  for (int i = 100; i >= 1; --i) ms.push_back(i);  // 1..100 ms, unsorted
  const FrameTimeStats s = frameTimeStats(ms);
  CHECK(s.frames == 100);
  CHECK(s.p50_ms == 50);
  CHECK(s.p90_ms == 90);
  CHECK(s.p99_ms == 99);
  CHECK(s.max_ms == 100);
  const FrameTimeStats one = frameTimeStats({7.5});
  CHECK(one.p50_ms == 7.5);
  CHECK(one.p99_ms == 7.5);
}
