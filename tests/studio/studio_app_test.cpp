// xmogen-studio end to end, as a user (or a CI job) runs it: a headless script that generates
// with the shipped model, masks, exports and saves; script and option errors that name the line
// or the option; unsaved work kept in the autosave and restored with --recover; and the real
// GLFW window under Xvfb, whose screenshot must show the viewport's figure.
#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/project_autosave.h"
#include "core/project_file.h"
#include "core/species_table.h"
#include "gif_decode.h"
#include "gltf_validation.h"
#include "render/skeleton_renderer.h"
#include "run_command.h"
#include "test_paths.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

std::string studioExe() { return XMOGEN_STUDIO_EXE; }

fs::path scratch(const std::string& name) {
  const fs::path p = test::freshTempPath("studio_" + name);
  fs::create_directories(p);
  return p;
}

void writeText(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The shipped bundle, or an empty path (and a WARN) when this checkout has none.
fs::path shippedModel() {
  const fs::path model = resourceDir() / "models" / "default";
  if (!fs::exists(model / "manifest.json")) {
    WARN("SKIPPED: no shipped model at " << model.string());
    return {};
  }
  return model;
}

// xmogen-studio with a project in `dir`, one LibTorch thread, the given model (or none).
std::string studio(const fs::path& dir, const fs::path& model, const std::string& args) {
  return studioExe() + " --project " + (dir / "p.xmogen.json").string() + " --threads 1" +
         (model.empty() ? std::string(" --model ") + (dir / "no_model").string()
                        : " --model " + model.string()) +
         " " + args;
}

// render::ViewColours' background as 8-bit RGB.
std::array<uint8_t, 3> viewportBackground() {
  const glm::vec3 c = render::ViewColours{}.background;
  return {static_cast<uint8_t>(c.r * 255 + 0.5f), static_cast<uint8_t>(c.g * 255 + 0.5f),
          static_cast<uint8_t>(c.b * 255 + 0.5f)};
}

bool differs(const uint8_t* p, const uint8_t* q, int tolerance) {
  for (int c = 0; c < 3; ++c)
    if (std::abs(int(p[c]) - int(q[c])) > tolerance) return true;
  return false;
}

}  // namespace

TEST_CASE("studio: a headless script generates, masks, exports and saves", "[studio]") {
  const fs::path model = shippedModel();
  if (model.empty()) return;
  const fs::path dir = scratch("script");
  const fs::path out = dir / "out";
  writeText(dir / "walk.script",
            "# a first take, exported three ways\n"
            "prompt a person walks forward\n"
            "species human_adult_man\n"
            "frames 40\n"
            "quality draft\n"
            "seed 3\n"
            "generate\n"
            "wait\n"
            "expect-takes 1\n"
            "scrub 12   # the playhead\n"
            "play\n"
            "frames-run 2\n"
            "pause\n"
            "mask 10 30\n"
            "export " +
                (out / "walk.glb").string() +
                "\n"
                "export " +
                (out / "walk.bvh").string() +
                " 24\n"
                "export " +
                (out / "walk.gif").string() +
                "\n"
                "export " +
                (out / "bare.glb").string() +
                " no-mesh\n"
                "wait\n"
                "expect-file " +
                (out / "walk.glb").string() +
                "\n"
                "save\n");
  const auto r =
      test::runCommand(studio(dir, model,
                              "--headless --frames 40 --script " + (dir / "walk.script").string() +
                                  " --screenshot " + (dir / "shot.png").string()));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("generated 1 take(s) of human_adult_man"));
  CHECK_THAT(r.output, Catch::Contains("saved"));

  for (const char* name : {"walk.glb", "walk.bvh", "walk.gif"}) {
    INFO(name);
    REQUIRE(fs::exists(out / name));
    CHECK(fs::file_size(out / name) > 0);
  }
  test::validateWithKhronos(out / "walk.glb");
  // The bone mesh unless the line says no-mesh (the Export panel's checkbox).
  CHECK(readFile(out / "walk.glb").find("\"xmogen_bones\"") != std::string::npos);
  REQUIRE(fs::exists(out / "bare.glb"));
  CHECK(readFile(out / "bare.glb").find("\"xmogen_bones\"") == std::string::npos);
  test::validateWithKhronos(out / "bare.glb");
  CHECK(readFile(out / "walk.bvh").rfind("HIERARCHY", 0) == 0);
  const test::DecodedGif gif = test::decodeGif(readFile(out / "walk.gif"));
  REQUIRE(gif.ok);
  CHECK(gif.frames > 1);

  const test::DecodedPng shot = test::decodePng(readFile(dir / "shot.png"));
  REQUIRE(shot.ok);
  CHECK(shot.width == 1280);
  CHECK(shot.height == 800);

  // The saved project reloads: one take of 40 frames with its mask; nothing left to recover.
  const Project p = loadProject(dir / "p.xmogen.json");
  REQUIRE(p.takes.size() == 1);
  CHECK(p.takes[0].frames() == 40);
  CHECK(p.takes[0].species == "human_adult_man");
  CHECK(p.takes[0].prompt == "a person walks forward");
  CHECK(p.takes[0].seed == 3);
  REQUIRE(p.mask.has_value());
  CHECK(p.mask->begin == 10);
  CHECK(p.mask->end == 30);
  CHECK_FALSE(fs::exists(autosavePathFor(dir / "p.xmogen.json")));
  fs::remove_all(dir);
}

TEST_CASE("studio: script errors name the file and the line, and exit 1", "[studio]") {
  const fs::path dir = scratch("script_errors");
  const auto run = [&](const std::string& name, const std::string& text) {
    writeText(dir / name, text);
    return test::runCommand(studio(dir, {}, "--headless --script " + (dir / name).string()));
  };

  // Checked at load, before anything runs.
  auto r = run("typo.script", "frames-run 1\n# fine so far\ngenrate\n");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("typo.script:3: unknown command 'genrate'"));
  r = run("args.script", "mask 10\n");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("args.script:1: mask: wrong number of arguments"));
  r = run("quality.script", "quality best\n");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("quality.script:1: quality: expected draft or final"));
  r = run("key.script", "key CTRL+NOPE\n");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("key.script:1: key: unknown key"));

  // Failing as they run.
  r = run("expect.script", "frames-run 1\nexpect-takes 2\n");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("expect.script:2: expect-takes: the project has 0 take(s)"));
  r = run("mask.script", "mask 1 2\n");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("mask.script:1: mask: no take is selected"));
  r = run("undo.script", "undo\n");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("undo.script:1: undo: there is nothing to undo"));
  r = run("file.script", "expect-file " + (dir / "absent.glb").string() + "\n");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("file.script:1: expect-file:"));
  // A job's error (here: no model) fails the line that started it.
  r = run("nomodel.script", "prompt a dog runs\ngenerate\nwait\n");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("warning: no model"));
  CHECK_THAT(r.output, Catch::Contains("nomodel.script:2: generate: no model is loaded"));

  // A missing script is named.
  r = test::runCommand(studio(dir, {}, "--headless --script " + (dir / "absent.script").string()));
  CHECK(r.exit_code != 0);
  CHECK_THAT(r.output, Catch::Contains((dir / "absent.script").string()));
  fs::remove_all(dir);
}

TEST_CASE("studio: usage errors exit 2 naming the option, --help exits 0", "[studio]") {
  auto r = test::runCommand(studioExe() + " --help");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("usage: xmogen-studio"));
  CHECK_THAT(r.output, Catch::Contains("--script FILE"));
  r = test::runCommand(studioExe() + " --frobnicate");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("unknown option --frobnicate"));
  r = test::runCommand(studioExe() + " --headless --frames many");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("--frames expects an integer"));
  r = test::runCommand(studioExe() + " --headless --size 1280");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("--size expects WxH"));
  r = test::runCommand(studioExe() + " --headless --screenshot shot.jpg");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("--screenshot writes a .png"));
  r = test::runCommand(studioExe() + " --headless --script");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("--script needs a value"));
}

TEST_CASE("studio: a project that does not load is left alone, --bench needs a model", "[studio]") {
  const fs::path dir = scratch("bad_project");
  const std::string bad = "{\"format\": \"something else\"}";
  writeText(dir / "p.xmogen.json", bad);
  auto r = test::runCommand(studio(dir, {}, "--headless --frames 1"));
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("p.xmogen.json"));
  CHECK_THAT(r.output, Catch::Contains("not starting over it"));
  CHECK(readFile(dir / "p.xmogen.json") == bad);

  r = test::runCommand(studioExe() + " --bench --model " + (dir / "no_model").string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("--bench needs a model"));
  fs::remove_all(dir);
}

TEST_CASE("studio: unsaved work is autosaved on quitting and restored with --recover", "[studio]") {
  const fs::path model = shippedModel();
  if (model.empty()) return;
  const fs::path dir = scratch("recover");
  writeText(dir / "gen.script", "prompt a person waves\nframes 40\ngenerate\nwait\n");
  auto r =
      test::runCommand(studio(dir, model, "--headless --script " + (dir / "gen.script").string()));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const fs::path autosave = autosavePathFor(dir / "p.xmogen.json");
  REQUIRE(fs::exists(autosave));
  CHECK_FALSE(fs::exists(dir / "p.xmogen.json"));

  // Offered, not taken, without --recover.
  writeText(dir / "none.script", "expect-takes 0\n");
  r = test::runCommand(studio(dir, model, "--headless --script " + (dir / "none.script").string()));
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("--recover"));

  writeText(dir / "keep.script", "expect-takes 1\nsave\n");
  r = test::runCommand(
      studio(dir, model, "--headless --recover --script " + (dir / "keep.script").string()));
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("recovered"));
  CHECK(loadProject(dir / "p.xmogen.json").takes.size() == 1);
  CHECK_FALSE(fs::exists(autosave));
  fs::remove_all(dir);
}

TEST_CASE("studio: unsaved work whose autosave fails is said to be lost, exit 1", "[studio]") {
  const fs::path model = shippedModel();
  if (model.empty()) return;
  const fs::path dir = scratch("lost");
  // The project's folder is a file: nothing can be written beside the project. The script's
  // `wait` fails on the generation's autosave already; quitting tries once more and must say
  // that the changes are lost, not that they were kept.
  writeText(dir / "blocker", "not a folder\n");
  const fs::path project = dir / "blocker" / "p.xmogen.json";
  writeText(dir / "gen.script", "prompt a person waves\nframes 40\ngenerate\nwait\n");
  const auto r =
      test::runCommand(studioExe() + " --project " + project.string() + " --threads 1 --model " +
                       model.string() + " --headless --script " + (dir / "gen.script").string());
  INFO(r.output);
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("autosave: ") && Catch::Contains("NOT kept") &&
                           Catch::Contains(autosavePathFor(project).string()));
  CHECK_THAT(r.output, !Catch::Contains("unsaved changes kept in"));
  // Each message once: those the script printed are not printed again on the way out.
  const std::string generated = "generated 1 take(s)";
  const size_t first = r.output.find(generated);
  REQUIRE(first != std::string::npos);
  CHECK(r.output.find(generated, first + 1) == std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("studio: the GLFW window under Xvfb draws the viewport", "[studio][xvfb]") {
  if (test::runCommand("command -v xvfb-run").exit_code != 0) {
    WARN("SKIPPED: xvfb-run is not installed (apt-get install xvfb)");
    return;
  }
  const fs::path model = shippedModel();
  if (model.empty()) return;
  const fs::path dir = scratch("xvfb");
  // The CGAE's T-pose of an animal no table knows: the viewport shows it without generating.
  writeText(dir / "okapi.script", "invent okapi\nwait\n");
  const auto r = test::runCommand("xvfb-run -a -s '-screen 0 1280x800x24' " +
                                  studio(dir, model,
                                         "--frames 20 --script " + (dir / "okapi.script").string() +
                                             " --screenshot " + (dir / "shot.png").string()));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const test::DecodedPng shot = test::decodePng(readFile(dir / "shot.png"));
  REQUIRE(shot.ok);
  REQUIRE(shot.width == 1280);
  REQUIRE(shot.height == 800);

  // The middle 30% of the window lies in the viewport: the floor's background shows there, and
  // the figure over it, in many colours (shaded bones, joints, shadows).
  const std::array<uint8_t, 3> background = viewportBackground();
  size_t near_background = 0, figure = 0, total = 0;
  std::set<uint32_t> colours;
  for (int y = shot.height * 35 / 100; y < shot.height * 65 / 100; ++y)
    for (int x = shot.width * 35 / 100; x < shot.width * 65 / 100; ++x) {
      const uint8_t* p = &shot.rgb[(static_cast<size_t>(y) * shot.width + x) * 3];
      ++total;
      if (!differs(p, background.data(), 24))
        ++near_background;
      else
        ++figure;
      colours.insert(uint32_t(p[0]) << 16 | uint32_t(p[1]) << 8 | p[2]);
    }
  INFO("near background " << near_background << ", figure " << figure << " of " << total << ", "
                          << colours.size() << " colours");
  CHECK(near_background > total / 10);
  CHECK(figure > total / 50);
  CHECK(colours.size() > 100);
  fs::remove_all(dir);
}
