// `xmogen tpose` (app/cli/tpose_command.cpp) against a bundle written here: a tiny CGAE trained
// for a few steps on the shipped table, saved as the "cgae" part the way the pipeline does
// (the module's named parameters and buffers), with the config and species table in the manifest.
#if XMOGEN_HAVE_TORCH

#include <unistd.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/npy.h"
#include "core/species_table.h"
#include "models/bundle.h"
#include "models/cgae.h"
#include "models/cgae_training.h"
#include "models/model_config.h"
#include "run_command.h"
#include "test_paths.h"

// After the LibTorch headers: glog defines a CHECK macro of its own.
#include <catch2/catch.hpp>

using namespace xmogen;
using xmogen::test::runCommand;
using xmogen::test::xmogenExe;

namespace {

class TposeBundle {
 public:
  TposeBundle() {
    dir_ = std::filesystem::temp_directory_path() /
           ("xmogen_tpose_" + std::to_string(static_cast<long>(::getpid())));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    torch::set_num_threads(1);
    const ModelConfig config = builtinModelConfig("tiny");
    Cgae model(config.cgae, 3);
    CgaeTrainingOptions options;
    options.steps = 60;
    options.seed = 3;
    options.beta = config.cgae.beta;
    trainCgae(model, builtinSpecies(), options);
    BundleWriter writer(bundle());
    writer.setConfig(config);
    writer.setSpecies(nlohmann::json::parse(readFile(resourceDir() / "species.json")));
    writer.addModule("cgae", *model);
    writer.commit();
  }
  ~TposeBundle() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::filesystem::path bundle() const { return dir_ / "bundle"; }
  std::filesystem::path file(const std::string& name) const { return dir_ / name; }

 private:
  std::filesystem::path dir_;
};

const TposeBundle& tposeBundle() {
  static TposeBundle b;
  return b;
}

std::string tpose(const std::string& rest) {
  return xmogenExe() + " tpose --model " + tposeBundle().bundle().string() + " " + rest;
}

}  // namespace

TEST_CASE("tpose: K samples as .npy, typical first, same seed same bytes", "[tpose]") {
  const TposeBundle& b = tposeBundle();
  const auto out = b.file("lion.npy");
  const auto r = runCommand(tpose("--species lion --samples 4 --seed 7 --out " + out.string()));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("through WordNet") == std::string::npos);  // a table row
  const NpyArray a = readNpy(out);
  REQUIRE((a.shape == std::vector<int64_t>{4, kNumJoints, 3}));
  // Floor at y = 0 for every sample; samples differ (z draws); a lion's height (withers ~1 m).
  for (int k = 0; k < 4; ++k) {
    double lowest = 1e9, highest = -1e9;
    for (int j = 0; j < kNumJoints; ++j) {
      lowest = std::min(lowest, a.data[(k * kNumJoints + j) * 3 + 1]);
      highest = std::max(highest, a.data[(k * kNumJoints + j) * 3 + 1]);
    }
    CHECK(lowest == Approx(0.0).margin(1e-5));
    CHECK(highest > 0.6);
    CHECK(highest < 2.0);
  }
  CHECK(a.data[kNumJoints * 3 + kHead * 3 + 2] != a.data[kHead * 3 + 2]);

  const auto again = b.file("lion2.npy"), other = b.file("lion3.npy");
  REQUIRE(
      runCommand(tpose("--species lion --samples 4 --seed 7 --out " + again.string())).exit_code ==
      0);
  REQUIRE(
      runCommand(tpose("--species lion --samples 4 --seed 8 --out " + other.string())).exit_code ==
      0);
  CHECK(readFile(out) == readFile(again));
  CHECK(readFile(out) != readFile(other));
  // The typical member does not depend on the seed.
  const NpyArray o = readNpy(other);
  for (int i = 0; i < kNumJoints * 3; ++i) CHECK(o.data[i] == a.data[i]);
}

TEST_CASE("tpose: a WordNet name outside the table, .json, .glb and .bvh", "[tpose]") {
  const TposeBundle& b = tposeBundle();
  const auto json_out = b.file("fox.json");
  const auto r =
      runCommand(tpose("--species \"arctic fox\" --samples 2 --out " + json_out.string()));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("through WordNet") != std::string::npos);
  const auto j = nlohmann::json::parse(readFile(json_out));
  CHECK(j["table_entry"].is_null());
  CHECK(j["plan"] == "quadruped");
  REQUIRE(j["samples"].size() == 2);
  CHECK(j["samples"][0]["joints"].size() == kNumJoints);
  CHECK(j["samples"][0]["bones"].size() == kNumBones);
  for (const auto& z : j["samples"][0]["z"]) CHECK(z.get<double>() == 0.0);

  const auto glb = b.file("woman.glb");
  const auto g = runCommand(tpose("--species woman --samples 3 --seed 2 --out " + glb.string()));
  INFO(g.output);
  REQUIRE(g.exit_code == 0);
  const std::string bytes = readFile(glb);
  REQUIRE(bytes.size() > 20);
  CHECK(bytes.substr(0, 4) == "glTF");
  CHECK(bytes.find("sample2") != std::string::npos);  // one take per sample
  const auto bvh = b.file("lion.bvh");
  REQUIRE(runCommand(tpose("--species lion --out " + bvh.string())).exit_code == 0);
  CHECK(readFile(bvh).rfind("HIERARCHY", 0) == 0);
}

TEST_CASE("tpose: errors exit non-zero, name the problem and write nothing", "[tpose]") {
  const TposeBundle& b = tposeBundle();
  const auto out = b.file("bad.npy");
  const auto unknown = runCommand(tpose("--species tigre --out " + out.string()));
  CHECK(unknown.exit_code == 1);
  CHECK(unknown.output.find("tiger") != std::string::npos);  // a suggestion
  const auto missing = runCommand(xmogenExe() + " tpose --species lion --model " +
                                  b.file("nope").string() + " --out " + out.string());
  CHECK(missing.exit_code == 1);
  CHECK(missing.output.find(b.file("nope").string()) != std::string::npos);
  CHECK(missing.output.find("does not exist") != std::string::npos);
  const auto bvh_many =
      runCommand(tpose("--species lion --samples 2 --out " + b.file("x.bvh").string()));
  CHECK(bvh_many.exit_code == 2);
  CHECK(bvh_many.output.find("one skeleton") != std::string::npos);
  const auto bad_ext = runCommand(tpose("--species lion --out " + b.file("x.txt").string()));
  CHECK(bad_ext.exit_code == 2);
  CHECK(runCommand(tpose("--species lion --samples 0 --out " + out.string())).exit_code == 2);
  CHECK_FALSE(std::filesystem::exists(out));
  // The default model path is named when it is absent.
  const auto dflt = runCommand("XMOGEN_RESOURCE_DIR=" + b.file("noresources").string() + " " +
                               xmogenExe() + " tpose --species lion --out " + out.string());
  CHECK(dflt.exit_code == 1);
  CHECK(dflt.output.find("models/default") != std::string::npos);
}

#endif  // XMOGEN_HAVE_TORCH
