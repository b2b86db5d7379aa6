// `xmogen generate`, `edit`, `transition` and `bench generate` as a user meets them: the same seed
// writes the same bytes, and every bad input (prompt, species, frames, bundle) exits 1 with a
// message that says what was expected and writes nothing. A tiny bundle is trained once through
// the CLI (the model's quality is tested in tests/models/xmogen_model_test.cpp).
#include <unistd.h>

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/clip_io.h"
#include "core/motion_metrics.h"
#include "core/sha256.h"
#include "core/species_table.h"
#include "core/zoo_dataset.h"
#include "gif_decode.h"
#include "run_command.h"
#include "test_paths.h"

// The verbs need a model; a build without LibTorch has none (they say so, tested in cli_test).
#if XMOGEN_HAVE_TORCH

namespace fs = std::filesystem;
using xmogen::test::runCommand;
using xmogen::test::xmogenExe;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p = xmogen::test::freshTempPath("generate_cli_" + name);
  fs::create_directories(p);
  return p;
}

// A zoo and a tiny bundle trained with `xmogen train all` (20 steps a stage), once per process.
struct TinyBundle {
  fs::path root = scratch("bundle");
  fs::path bundle = root / "tiny";
  TinyBundle() {
    xmogen::ZooDatasetOptions zoo;
    zoo.out = root / "zoo";
    zoo.clips = 60;
    zoo.seed = 2;
    zoo.species = {"human_adult_man", "dog_labrador", "horse", "giraffe"};
    zoo.jobs = 1;
    xmogen::writeZooDataset(zoo, xmogen::builtinSpecies());
    const auto r =
        runCommand(xmogenExe() + " train all --config tiny --steps 20 --threads 1 --data " +
                   zoo.out.string() + " --out " + bundle.string());
    REQUIRE(r.exit_code == 0);
  }
  ~TinyBundle() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
  std::string model() const { return " --model " + bundle.string() + " --threads 1"; }
};

const TinyBundle& tinyBundle() {
  static TinyBundle b;
  return b;
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

}  // namespace

TEST_CASE("generate cli: the same seed writes the same bytes, formats by extension",
          "[cli][generate]") {
  const TinyBundle& b = tinyBundle();
  const fs::path dir = scratch("same_seed");
  const std::string base = xmogenExe() + " generate 'a dog trots forward' --species dog_labrador" +
                           " --frames 48 --seed 7" + b.model() + " --out ";
  for (const char* name : {"a.npy", "b.npy", "c.glb", "d.bvh"}) {
    const auto r = runCommand(base + (dir / name).string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("48 frames") != std::string::npos);
  }
  CHECK(xmogen::sha256File(dir / "a.npy") == xmogen::sha256File(dir / "b.npy"));
  // Several --out: one generation written in each format, the same bytes as separate runs.
  // (Same file names in a sub-folder: a .glb names its animation after the file's stem.)
  fs::create_directories(dir / "multi");
  const auto multi = runCommand(
      base + (dir / "multi/a.npy").string() + " --out " + (dir / "multi/c.glb").string() +
      " --out " + (dir / "multi/d.bvh").string() + " --out " + (dir / "multi/p.gif").string());
  INFO(multi.output);
  REQUIRE(multi.exit_code == 0);
  CHECK(multi.output.find("generated 1 motion in") != std::string::npos);
  for (const char* name : {"a.npy", "c.glb", "d.bvh"})
    CHECK(xmogen::sha256File(dir / "multi" / name) == xmogen::sha256File(dir / name));
  // A .glb has the bone mesh unless --no-mesh.
  CHECK(xmogen::readFile(dir / "c.glb").find("\"xmogen_bones\"") != std::string::npos);
  REQUIRE(runCommand(base + (dir / "multi/bare.glb").string() + " --no-mesh").exit_code == 0);
  CHECK(xmogen::readFile(dir / "multi/bare.glb").find("\"xmogen_bones\"") == std::string::npos);
  // The preview: one GIF frame per generated frame (20 fps, 5 cs each).
  const xmogen::test::DecodedGif gif =
      xmogen::test::decodeGif(xmogen::readFile(dir / "multi/p.gif"));
  CHECK(gif.frames == 48);
  CHECK(runCommand(base + (dir / "n.npy").string() + " --out " + (dir / "n.npy").string())
            .exit_code == 2);
  CHECK_FALSE(fs::exists(dir / "n.npy"));
  const auto other = runCommand(xmogenExe() + " generate 'a dog trots forward' --species " +
                                "dog_labrador --frames 48 --seed 8" + b.model() + " --out " +
                                (dir / "e.npy").string());
  REQUIRE(other.exit_code == 0);
  CHECK(xmogen::sha256File(dir / "a.npy") != xmogen::sha256File(dir / "e.npy"));
  // An unseen species goes through WordNet and the CGAE; variants are batched.
  const auto okapi = runCommand(xmogenExe() + " generate 'an okapi walks' --species okapi" +
                                " --variants 2" + b.model() + " --out " + (dir / "o.npy").string());
  INFO(okapi.output);
  CHECK(okapi.exit_code == 0);
  CHECK(fs::exists(dir / "o-1.npy"));
  CHECK(fs::exists(dir / "o-2.npy"));

  // edit and transition on what generate wrote.
  const auto edit = runCommand(xmogenExe() + " edit " + (dir / "a.npy").string() +
                               " --species dog_labrador --mask 10:30 --prompt 'the dog sits'" +
                               b.model() + " --out " + (dir / "edit.npy").string());
  INFO(edit.output);
  CHECK(edit.exit_code == 0);
  const auto bridge = runCommand(
      xmogenExe() + " transition " + (dir / "a.npy").string() + " " + (dir / "e.npy").string() +
      " --species-a dog_labrador --bridge 16" + b.model() + " --out " + (dir / "t.glb").string());
  INFO(bridge.output);
  CHECK(bridge.exit_code == 0);
  CHECK(fs::exists(dir / "t.glb"));
  // It says which frames of A and B it kept (whole tokens of 4 frames): the counts add up.
  const int a_frames = xmogen::readClipNpy(dir / "a.npy").frames;
  const int e_frames = xmogen::readClipNpy(dir / "e.npy").frames;
  const int a_last = (a_frames - 1) / 4 * 4, e_last = (e_frames - 1) / 4 * 4;
  CHECK(bridge.output.find("(frames 0-" + std::to_string(a_last) + " of " +
                           std::to_string(a_frames) + ")") != std::string::npos);
  CHECK(bridge.output.find(
            "(frames 1-" + std::to_string(e_last) + " of " + std::to_string(e_frames) +
            "): " + std::to_string(a_last + 1 + 16 + e_last) + " frames") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("generate cli: bad prompts, species, frames and bundles exit 1 and write nothing",
          "[cli][generate]") {
  const TinyBundle& b = tinyBundle();
  const fs::path dir = scratch("refusals");
  const fs::path out = dir / "x.npy";
  auto run = [&](const std::string& prompt, const std::string& rest) {
    return runCommand(xmogenExe() + " generate " + prompt + " " + rest + " --out " + out.string());
  };
  struct Case {
    std::string prompt, rest, expect;
  };
  const std::string long_prompt(10000, 'a');
  const Case cases[] = {
      {"''", "--species human" + b.model(), "empty"},
      {"'   '", "--species human" + b.model(), "empty"},
      {quoted(long_prompt), "--species human" + b.model(), "10000"},
      {"\"$(printf 'a dog \\377 runs')\"", "--species dog_labrador" + b.model(), "UTF-8"},
      {"'walks'", "--species blorptwig" + b.model(), "blorptwig"},
      {"'walks'", "--species human --frames 5000" + b.model(), "outside the range"},
      {"'walks'", "--species human --config default" + b.model(), "config 'tiny'"},
      {"'walks'", "--species human --model " + (dir / "nothing").string(), "does not exist"},
  };
  for (const Case& c : cases) {
    const auto r = run(c.prompt, c.rest);
    INFO(c.prompt.substr(0, 40) << " " << c.rest << "\n" << r.output.substr(0, 400));
    CHECK(r.exit_code == 1);
    CHECK(r.output.find(c.expect) != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
  // Usage errors exit 2.
  CHECK(run("'walks'", "--species human --steps 0" + b.model()).exit_code == 2);
  CHECK(runCommand(xmogenExe() + " generate 'walks' --out x.txt").exit_code == 2);
  // A GIF plays at most 50 fps: refused before generating, so the .npy beside it is not written
  // either (it once was, and the run then failed on the .gif).
  const fs::path gif = dir / "x.gif";
  const auto fast_gif =
      run("'walks'", "--species human --fps 60 --out " + gif.string() + b.model());
  CHECK(fast_gif.exit_code == 2);
  CHECK(fast_gif.output.find("at most 50 fps") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  CHECK_FALSE(fs::exists(gif));
  CHECK(run("'walks'", "--species human --fps 0" + b.model()).exit_code == 2);
  const auto cold = run("'walks'", "--species human --individual -1" + b.model());
  CHECK(cold.exit_code == 2);
  CHECK(cold.output.find("--individual expects a temperature in [0, 10], got '-1'") !=
        std::string::npos);
  // Settings beyond any use overflowed to NaN motion written exit 0: refused before the model.
  const Case beyond[] = {
      {"'walks'", "--guidance 1e10", "guidance must be in [0, 100], got 1e+10"},
      {"'walks'", "--guidance -5", "guidance must be in [0, 100], got -5"},
      {"'walks'", "--temperature 1e30", "temperature must be in [0, 10], got 1e+30"},
      {"'walks'", "--individual 1e5", "in [0, 10], got '1e5'"},
      {"'walks'", "--seed 1 --seed 2", "--seed is given 2 times; expected once"},
  };
  for (const Case& c : beyond) {
    const auto r = run(c.prompt, "--species human " + c.rest + b.model());
    INFO(c.rest << "\n" << r.output.substr(0, 400));
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(c.expect) != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
  // Several --out: one that cannot be written is refused before any is, so an existing file
  // among them keeps its bytes.
  const fs::path keep = dir / "keep.npy";
  xmogen::writeFileAtomically(keep, "the user's file");
  const auto late =
      runCommand(xmogenExe() + " generate 'walks' --species human" + b.model() + " --out " +
                 keep.string() + " --out " + (dir / "no/such/folder/x.glb").string());
  CHECK(late.exit_code == 1);
  CHECK(late.output.find("does not exist") != std::string::npos);
  CHECK(xmogen::readFile(keep) == "the user's file");
  // A comma is part of a file name, not a list.
  const fs::path comma = dir / "a,b.npy";
  const auto with_comma = runCommand(xmogenExe() + " generate 'walks' --species human --frames 48" +
                                     b.model() + " --out '" + comma.string() + "'");
  INFO(with_comma.output);
  CHECK(with_comma.exit_code == 0);
  CHECK(fs::exists(comma));
  CHECK(runCommand(xmogenExe() + " edit in.npy --mask 3-9 --prompt hi --out x.npy").exit_code == 2);
  fs::remove_all(dir);
}

TEST_CASE(
    "generate cli: --bones generates on the file's skeleton, a bad file exits 1 naming "
    "the field, and writes nothing",
    "[cli][generate]") {
  const TinyBundle& b = tinyBundle();
  const fs::path dir = scratch("bones");
  // An animator's okapi: the CGAE's T-pose (xmogen tpose), its neck made twice as long.
  const auto tpose = runCommand(xmogenExe() + " tpose --species okapi --model " +
                                b.bundle.string() + " --out " + (dir / "okapi.json").string());
  INFO(tpose.output);
  REQUIRE(tpose.exit_code == 0);
  std::ifstream tpose_in(dir / "okapi.json");
  const nlohmann::json predicted = nlohmann::json::parse(tpose_in);
  std::vector<double> bones = predicted.at("samples").at(0).at("bones").get<std::vector<double>>();
  REQUIRE(bones.size() == size_t(xmogen::kNumBones));
  bones[xmogen::kNeck - 1] *= 2;
  xmogen::writeFileAtomically(dir / "rig.json", nlohmann::json{{"bones", bones}}.dump());

  const std::string base = xmogenExe() + " generate 'an okapi walks' --species okapi --frames 48" +
                           b.model() + " --bones ";
  const auto rig =
      runCommand(base + (dir / "rig.json").string() + " --out " + (dir / "rig.npy").string());
  INFO(rig.output);
  REQUIRE(rig.exit_code == 0);
  CHECK(rig.output.find("on the bones of " + (dir / "rig.json").string()) != std::string::npos);
  const xmogen::BoneLengths got = xmogen::meanBoneLengths(xmogen::readClipNpy(dir / "rig.npy"));
  for (int i = 0; i < xmogen::kNumBones; ++i) CHECK(std::abs(got[i] - bones[i]) < 1e-4);
  // tpose's own output is a bones file too: its first sample's bones, the CGAE's.
  const auto own =
      runCommand(base + (dir / "okapi.json").string() + " --out " + (dir / "own.npy").string());
  REQUIRE(own.exit_code == 0);
  const xmogen::BoneLengths own_bones =
      xmogen::meanBoneLengths(xmogen::readClipNpy(dir / "own.npy"));
  CHECK(std::abs(own_bones[xmogen::kNeck - 1] - bones[xmogen::kNeck - 1] / 2) < 1e-4);

  struct Case {
    std::string name, text, expect;
  };
  std::vector<double> negative = bones, part_tail = bones;
  negative[xmogen::kLeftAnkle - 1] = -0.1;
  part_tail[xmogen::kTail3 - 1] = 0;
  const Case cases[] = {
      {"missing.json", "", "cannot open"},
      {"text.json", "bones: 1 2 3", "not JSON"},
      {"short.json", R"({"bones": [0.1, 0.2]})", "field 'bones' must be an array of 24 numbers"},
      {"none.json", R"({"lengths": []})", "no field 'bones'"},
      {"string.json", nlohmann::json{{"bones", std::vector<std::string>(24, "x")}}.dump(),
       "bones[0] (left_hip) is \"x\"; expected a number"},
      {"negative.json", nlohmann::json{{"bones", negative}}.dump(),
       "bones[6] (left_ankle) is -0.1; expected > 0"},
      {"tail.json", nlohmann::json{{"bones", part_tail}}.dump(), "partly 0"},
      {"cm.json", nlohmann::json{{"bones", bones}, {"units", "cm"}}.dump(), "expected \"metres\""},
      // Finite, and no body: they decoded to NaN before the bounds.
      {"huge.json", nlohmann::json{{"bones", std::vector<double>(24, 1e300)}}.dump(),
       "bones[0] (left_hip) is 1e+300 m; expected 0.001 to 20 m"},
      {"tiny.json", nlohmann::json{{"bones", std::vector<double>(24, 1e-30)}}.dump(),
       "bones[0] (left_hip) is 1e-30 m; expected 0.001 to 20 m"},
      {"bigint.json", "{\"bones\": [" + std::string(400, '9') + "]}", "not JSON"},
  };
  const fs::path out = dir / "x.npy";
  for (const Case& c : cases) {
    if (!c.text.empty()) xmogen::writeFileAtomically(dir / c.name, c.text);
    const auto r = runCommand(base + (dir / c.name).string() + " --out " + out.string());
    INFO(c.name << "\n" << r.output.substr(0, 400));
    CHECK(r.exit_code == 1);
    CHECK(r.output.find((dir / c.name).string()) != std::string::npos);
    CHECK(r.output.find(c.expect) != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
  fs::create_directories(dir / "folder.json");
  const auto folder = runCommand(base + (dir / "folder.json").string() + " --out " + out.string());
  CHECK(folder.exit_code == 1);
  CHECK(folder.output.find("is a folder; expected a bones file") != std::string::npos);
  CHECK(runCommand(base + (dir / "rig.json").string() + " --individual 0.5 --out " + out.string())
            .exit_code == 2);
  CHECK_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST_CASE("bench generate cli: prints seconds per motion, FLOPs and the share of the peak",
          "[cli][generate]") {
  const auto r =
      runCommand(xmogenExe() + " bench generate --config tiny --frames 32 --repeats 2 --threads 1");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  for (const char* word : {"seconds per motion", "FLOPs per motion", "matmul peak"})
    CHECK(r.output.find(word) != std::string::npos);
}

#endif  // XMOGEN_HAVE_TORCH
