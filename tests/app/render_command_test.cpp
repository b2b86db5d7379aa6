// `xmogen render` end to end: GIF, PNG and frame folders come out and decode (stb_image), and
// bad arguments exit non-zero with a message and write nothing.
#include <filesystem>
#include <set>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/clip_io.h"
#include "core/export_test_clips.h"
#include "gif_decode.h"
#include "run_command.h"
#include "test_paths.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

size_t filesIn(const fs::path& dir) {
  return fs::exists(dir) ? std::distance(fs::directory_iterator(dir), fs::directory_iterator()) : 0;
}

}  // namespace

TEST_CASE("render cli writes a GIF with one frame per clip frame", "[render][cli]") {
  const fs::path dir = test::freshTempPath("render_cli_gif");
  fs::create_directories(dir);
  const Species& tiger = builtinSpecies().at("tiger");
  writeClipNpy(dir / "tiger.npy", test::zooLikeClip(tiger, 43));
  const std::string exe = test::xmogenExe() + " render " + (dir / "tiger.npy").string();

  auto r = test::runCommand(exe + " --species tiger --gif " + (dir / "t.gif").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("43 frames"));
  test::DecodedGif g = test::decodeGif(readFile(dir / "t.gif"));
  REQUIRE(g.ok);
  CHECK(g.frames == 43);
  CHECK(g.width == 480);
  CHECK(g.height == 360);
  CHECK(g.delays_ms == std::vector<int>(43, 50));

  // Resampled to 10 fps: floor(42 * 10 / 20) + 1 frames of 10 cs; another size.
  r = test::runCommand(exe + " --species tiger --fps 10 --size 200x150 --gif " +
                       (dir / "slow.gif").string());
  REQUIRE(r.exit_code == 0);
  g = test::decodeGif(readFile(dir / "slow.gif"));
  REQUIRE(g.ok);
  CHECK(g.frames == 22);
  CHECK(g.width == 200);
  CHECK(g.height == 150);
  CHECK(g.delays_ms == std::vector<int>(22, 100));
  fs::remove_all(dir);
}

TEST_CASE("render cli draws with GL offscreen, or the stick figure with --software",
          "[render][cli]") {
  const fs::path dir = test::freshTempPath("render_cli_backend");
  fs::create_directories(dir);
  writeClipNpy(dir / "tiger.npy", test::zooLikeClip(builtinSpecies().at("tiger"), 12));
  const std::string exe = test::xmogenExe() + " render " + (dir / "tiger.npy").string() +
                          " --species tiger --size 160x120 --frame 5 --png ";
  const auto distinctColours = [&](const fs::path& png) {
    const test::DecodedPng p = test::decodePng(readFile(png));
    REQUIRE(p.ok);
    std::set<int> colours;
    for (size_t i = 0; i < p.rgb.size(); i += 3)
      colours.insert(p.rgb[i] << 16 | p.rgb[i + 1] << 8 | p.rgb[i + 2]);
    return colours.size();
  };
  auto r = test::runCommand(exe + (dir / "soft.png").string() + " --software");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("stick figure"));
  // The stick figure's fixed palette has fewer than 64 colours.
  CHECK(distinctColours(dir / "soft.png") < 64);
#ifdef XMOGEN_HAVE_RENDER
  r = test::runCommand(exe + (dir / "gl.png").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("(GL"));
  // Shading and anti-aliasing: hundreds of colours.
  CHECK(distinctColours(dir / "gl.png") > 200);
  // A wrong backend name is refused by name, and --software still works without GL.
  r = test::runCommand("XMOGEN_GL_BACKEND=vulkan " + exe + (dir / "x.png").string());
  CHECK_THAT(r.output, Catch::Contains("XMOGEN_GL_BACKEND"));
#endif
  fs::remove_all(dir);
}

TEST_CASE("render cli writes one PNG or a folder of frames", "[render][cli]") {
  const fs::path dir = test::freshTempPath("render_cli_png");
  fs::create_directories(dir);
  const Species& man = builtinSpecies().at("human_adult_man");
  writeClipNpy(dir / "man.npy", test::zooLikeClip(man, 12));
  const std::string exe =
      test::xmogenExe() + " render " + (dir / "man.npy").string() + " --species human_adult_man";

  auto r =
      test::runCommand(exe + " --png " + (dir / "f.png").string() + " --frame 11 --size 64x48");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const test::DecodedPng png = test::decodePng(readFile(dir / "f.png"));
  REQUIRE(png.ok);
  CHECK(png.width == 64);
  CHECK(png.height == 48);

  // A folder: frame_0000.png .. frame_0011.png; stale frames of a longer earlier clip go.
  fs::create_directories(dir / "frames");
  writeFileAtomically(dir / "frames" / "frame_0030.png", "stale");
  writeFileAtomically(dir / "frames" / "frame_99999999999999999999.png", "stale");  // past a long
  writeFileAtomically(dir / "frames" / "notes.txt", "kept");
  r = test::runCommand(exe + " --size 32x32 --out " + (dir / "frames").string());
  REQUIRE(r.exit_code == 0);
  CHECK(filesIn(dir / "frames") == 13);
  CHECK(test::decodePng(readFile(dir / "frames" / "frame_0011.png")).ok);
  CHECK(!fs::exists(dir / "frames" / "frame_0012.png"));
  CHECK(!fs::exists(dir / "frames" / "frame_0030.png"));
  CHECK(!fs::exists(dir / "frames" / "frame_99999999999999999999.png"));
  CHECK(fs::exists(dir / "frames" / "notes.txt"));
  fs::remove_all(dir);
}

TEST_CASE("render cli refuses bad arguments and writes nothing", "[render][cli]") {
  const fs::path dir = test::freshTempPath("render_cli_bad");
  fs::create_directories(dir);
  const Species& man = builtinSpecies().at("human_adult_man");
  writeClipNpy(dir / "man.npy", test::zooLikeClip(man, 10));
  std::vector<float> wrong(10 * 24 * 3, 0.5f);
  writeNpyFloat32(dir / "wrong_shape.npy", {10, 24, 3}, wrong.data());
  const std::string exe = test::xmogenExe() + " render ";
  const std::string in = (dir / "man.npy").string(), gif = " --gif " + (dir / "x.gif").string();

  struct Case {
    std::string args;
    int exit_code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {in + gif, 2, "--species"},
      {(dir / "wrong_shape.npy").string() + " --species human_adult_man" + gif, 1,
       "wrong_shape.npy"},
      {(dir / "missing.npy").string() + " --species human_adult_man" + gif, 1, "missing.npy"},
      {in + " --species humn" + gif, 1, "humn"},
      {in + " --species human_adult_man", 2, "--gif"},
      {in + " --species human_adult_man" + gif + " --png " + (dir / "x.png").string(), 2,
       "exactly one"},
      {in + " --species human_adult_man --gif " + (dir / "x.png").string(), 2, ".gif"},
      {in + " --species human_adult_man --fps 60" + gif, 2, "--fps"},
      {in + " --species human_adult_man --size 480by360" + gif, 2, "--size"},
      {in + " --species human_adult_man --size 8x8" + gif, 2, "--size"},
      {in + " --species human_adult_man --frame 2" + gif, 2, "--frame"},
      {in + " --species human_adult_man --frame 10 --png " + (dir / "x.png").string(), 1,
       "--frame 10"},
      {in + " --species human_adult_man --out " + (dir / "man.npy").string(), 1, "not a directory"},
  };
  for (const Case& c : cases) {
    const auto r = test::runCommand(exe + c.args);
    INFO(c.args << "\n" << r.output);
    CHECK(r.exit_code == c.exit_code);
    CHECK_THAT(r.output, Catch::Contains(c.message));
  }
  CHECK(filesIn(dir) == 2);  // only the two inputs
  fs::remove_all(dir);
}
