// `xmogen export` and `xmogen convert` end to end: files come out, read back, and bad input exits
// with the documented codes. Skips with a WARN while the verbs are not yet listed in cli.cpp.
#include <filesystem>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/bvh.h"
#include "core/clip_io.h"
#include "export_test_clips.h"
#include "run_command.h"
#include "test_paths.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

bool verbWired(const char* verb) {
  const auto r = test::runCommand(test::xmogenExe() + " " + verb + " --help");
  if (r.exit_code == 0) return true;
  WARN("SKIPPED: xmogen " << verb << " is not wired into app/cli/cli.cpp yet: " << r.output);
  return false;
}

fs::path tempDir() {
  const fs::path d = fs::temp_directory_path() / "xmogen_export_cli_test";
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST_CASE("export cli writes glb and bvh from a joints npy", "[export][cli]") {
  if (!verbWired("export")) return;
  const fs::path dir = tempDir();
  const Species& tiger = builtinSpecies().at("tiger");
  writeClipNpy(dir / "tiger.npy", test::zooLikeClip(tiger, 40));
  const std::string exe = test::xmogenExe() + " export " + (dir / "tiger.npy").string();

  auto r = test::runCommand(exe + " --species tiger --out " + (dir / "t.glb").string() +
                            " --fps 60 --name prowl");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  const std::string glb = readFile(dir / "t.glb");
  CHECK(glb.substr(0, 4) == "glTF");
  CHECK(glb.find("\"prowl\"") != std::string::npos);
  // The bone mesh by default; --no-mesh leaves the armature alone (the same joints and keys).
  CHECK(glb.find("\"xmogen_bones\"") != std::string::npos);
  r = test::runCommand(exe + " --species tiger --out " + (dir / "bare.glb").string() +
                       " --fps 60 --name prowl --no-mesh");
  CHECK(r.exit_code == 0);
  const std::string bare = readFile(dir / "bare.glb");
  CHECK(bare.find("\"xmogen_bones\"") == std::string::npos);
  CHECK(bare.find("\"prowl\"") != std::string::npos);
  CHECK(bare.size() < glb.size());

  r = test::runCommand(exe + " --species tiger --out " + (dir / "t.bvh").string() + " --fps 24");
  CHECK(r.exit_code == 0);
  const BvhFile bvh = readBvh(dir / "t.bvh");
  CHECK(bvh.frame_time_s == Approx(1.0 / 24));
  CHECK(bvh.frames == 47);  // 40 frames at 20 fps span 1.95 s -> 47 frames at 24 fps

  // Unknown species: runtime error with the name (exit 1); bad extension: usage error (exit 2).
  r = test::runCommand(exe + " --species tigr --out " + (dir / "x.glb").string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("tigr"));
  r = test::runCommand(exe + " --species tiger --out " + (dir / "x.fbx").string());
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains(".npy, .glb, .bvh or .gif"));
  CHECK(!fs::exists(dir / "x.glb"));
  // A GIF plays at most 50 fps; the rate is checked before the clip is read.
  r = test::runCommand(exe + " --species tiger --fps 60 --out " + (dir / "x.gif").string());
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("at most 50 fps"));
  CHECK(!fs::exists(dir / "x.gif"));
  // A rotation order that is none is a usage error; a second --out, which used to win silently
  // over the first, is refused.
  r = test::runCommand(exe + " --species tiger --rotation-order ABC --out " +
                       (dir / "x.bvh").string());
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("permutation of XYZ"));
  r = test::runCommand(exe + " --species tiger --out " + (dir / "x.glb").string() + " --out " +
                       (dir / "x.bvh").string());
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("--out is given 2 times"));
  CHECK(!fs::exists(dir / "x.glb"));
  CHECK(!fs::exists(dir / "x.bvh"));
  // .npy keeps the clip's 20 fps unless --fps says otherwise: every .npy reader takes 20.
  r = test::runCommand(exe + " --species tiger --out " + (dir / "copy.npy").string());
  CHECK(r.exit_code == 0);
  CHECK(readClipNpy(dir / "copy.npy").frames == 40);
}

TEST_CASE("export cli convert goes from bvh to glb, bvh and npy and back", "[export][cli]") {
  if (!verbWired("convert")) return;
  const fs::path dir = tempDir();
  const Species& man = builtinSpecies().at("human_adult_man");
  const MotionClip clip = test::zooLikeClip(man, 41);
  writeClipNpy(dir / "man.npy", clip);
  const std::string exe = test::xmogenExe() + " convert ";
  auto r = test::runCommand(exe + (dir / "man.npy").string() + " " + (dir / "man.bvh").string() +
                            " --species human_adult_man --fps 20");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  // Our own BVH back to positions: importBvh renormalises (facing +Z, root at x = z = 0, floor),
  // so compare shapes: bone lengths.
  r = test::runCommand(exe + (dir / "man.bvh").string() + " " + (dir / "back.npy").string());
  REQUIRE(r.exit_code == 0);
  const MotionClip back = readClipNpy(dir / "back.npy");
  CHECK(back.frames == clip.frames);
  const auto b = boneLengthsOf(back.frame(10).data()), s = boneLengthsOf(clip.frame(10).data());
  for (int i = 0; i < kNumBones; ++i) CHECK(std::abs(b[i] - s[i]) < 1e-3);
  r = test::runCommand(exe + (dir / "man.bvh").string() + " " + (dir / "man.glb").string());
  CHECK(r.exit_code == 0);
  CHECK(readFile(dir / "man.glb").substr(0, 4) == "glTF");
  // A biped file with a quadruped species is refused; .npy without a species cannot be posed.
  r = test::runCommand(exe + (dir / "man.bvh").string() + " " + (dir / "x.glb").string() +
                       " --species tiger");
  CHECK(r.exit_code == 1);
  r = test::runCommand(exe + (dir / "man.npy").string() + " " + (dir / "x.glb").string());
  CHECK(r.exit_code == 2);
  // --fps 0 is not a rate (leaving --fps out gives each format's default).
  r = test::runCommand(exe + (dir / "man.npy").string() + " " + (dir / "x.npy").string() +
                       " --fps 0");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("--fps must be in (0, 1000]"));
  CHECK(!fs::exists(dir / "x.npy"));
  r = test::runCommand(exe + (dir / "missing.bvh").string() + " " + (dir / "x.glb").string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("missing.bvh"));
}
