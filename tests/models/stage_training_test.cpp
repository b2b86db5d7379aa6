// The training pipeline (models/stage_training.h) and `xmogen train` end to end: bundles that
// Bundle::open accepts, falling losses, an exact resume of a SIGKILLed CLI run, and refusals that
// leave the bundle untouched. Tiny config, the 150-clip test zoo.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/sha256.h"
#include "models/bundle.h"
#include "models/mcm.h"
#include "models/model_config.h"
#include "models/motion_ae.h"
#include "models/stage_training.h"
#include "models/tensor_file.h"
#include "tests/models/ae_test_zoo.h"
#include "tests/models/checkpoint_kill.h"
#include "tests/models/child_process.h"
#include "tests/models/run_log.h"
#include "tests/models/tiny_stage_run.h"
#include "tests/run_command.h"
#include "tests/test_paths.h"

using xmogen::test::checkpointStep;
using xmogen::test::runUntilCheckpointThenKill;

namespace fs = std::filesystem;
using nlohmann::json;

namespace xmogen {
namespace {

fs::path freshDir(const std::string& name) { return test::freshBundlePath("stage_" + name); }

std::string trainCommand(const std::string& stage, const fs::path& out, const std::string& extra) {
  return std::string(XMOGEN_XMOGEN_EXE) + " train " + stage + " --data " +
         test::aeTestZoo().dir().string() + " --config tiny --threads 1 --out " + out.string() +
         " " + extra;
}

// sha256 of every file under `dir`, by relative path: "byte-identical" in one comparison.
std::map<std::string, std::string> folderHashes(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = sha256File(e.path());
  return out;
}

double maxDifference(const TensorMap& a, const TensorMap& b) {
  double diff = 0;
  REQUIRE(a.size() == b.size());
  for (const auto& [name, t] : a)
    diff = std::max(
        diff, (t.to(torch::kFloat64) - b.at(name).to(torch::kFloat64)).abs().max().item<double>());
  return diff;
}

// First and last logged losses (each line is a mean over log_every steps).
std::pair<double, double> firstAndLastLoss(const fs::path& log) {
  const auto lines = test::readRunLog(log);
  REQUIRE(lines.size() >= 2);
  return {lines.front().at("loss").get<double>(), lines.back().at("loss").get<double>()};
}

}  // namespace

TEST_CASE("train pipeline: ae then mcm through the CLI give a bundle with both parts",
          "[stage_training]") {
  const fs::path out = freshDir("ae_mcm");
  const auto ae = test::runCommand(trainCommand("ae", out, "--steps 60 --seed 5"));
  INFO(ae.output);
  REQUIRE(ae.exit_code == 0);
  const auto mcm = test::runCommand(trainCommand("mcm", out, "--steps 40 --seed 5"));
  INFO(mcm.output);
  REQUIRE(mcm.exit_code == 0);

  const Bundle bundle = Bundle::open(out);  // verifies every file's size and sha256
  CHECK(bundle.configName() == "tiny");
  CHECK(bundle.hasPart("ae"));
  CHECK(bundle.hasPart("mcm"));
  CHECK_FALSE(bundle.hasPart("gen"));
  const json& files = bundle.manifest().at("files");
  CHECK(files.at("ae.safetensors").at("sha256").get<std::string>().size() == 64);
  CHECK(files.at("mcm.safetensors").at("sha256").get<std::string>().size() == 64);
  CHECK_FALSE(bundle.species().is_null());
  const json& stages = bundle.manifest().at("stages");
  CHECK(stages.at("ae").at("command_line").get<std::string>().find("train ae") !=
        std::string::npos);
  CHECK(stages.at("ae").at("seed") == 5);
  CHECK(stages.at("mcm").at("steps") == 40);
  CHECK(
      bundle.manifest().at("created_by").at("command_line").get<std::string>().find("train mcm") !=
      std::string::npos);

  // The parts load into freshly built modules of the tiny config (rule 3 of bundle.h).
  const ModelConfig config = builtinModelConfig("tiny");
  const FeatureStats stats = bundle.stats();
  MotionAe model(config.ae, stats);
  bundle.loadInto("ae", *model);
  Mcm mcm_model(config.mcm, config.ae.latent);
  bundle.loadInto("mcm", *mcm_model);
  // The run folders sit next to the bundle, not inside it.
  CHECK(fs::exists(out.string() + ".runs/ae/log.jsonl"));
  CHECK(fs::exists(out.string() + ".runs/mcm/checkpoint.safetensors"));
  CHECK_FALSE(fs::exists(out / "log.jsonl"));

  // Refusals leave the bundle byte-identical and exit 1.
  const auto before = folderHashes(out);
  const auto wrong_config = test::runCommand(std::string(XMOGEN_XMOGEN_EXE) + " train mcm --data " +
                                             test::aeTestZoo().dir().string() +
                                             " --config default --steps 2 --out " + out.string());
  CHECK(wrong_config.exit_code == 1);
  CHECK_THAT(wrong_config.output, Catch::Contains("config 'tiny'"));
  const auto missing = test::runCommand(trainCommand("gen", out, "--steps 2"));
  CHECK(missing.exit_code == 1);
  CHECK_THAT(missing.output, Catch::Contains("run `xmogen train textenc"));
  const auto no_checkpoint = test::runCommand(trainCommand("cgae", out, "--steps 2 --resume"));
  CHECK(no_checkpoint.exit_code == 1);
  CHECK_THAT(no_checkpoint.output, Catch::Contains("no checkpoint to resume from"));
  // The mcm checkpoint is of a 40-step run: a resume with other steps cannot continue it.
  const auto shorter = test::runCommand(trainCommand("mcm", out, "--steps 2 --resume"));
  CHECK(shorter.exit_code == 1);
  CHECK_THAT(shorter.output, Catch::Contains("mcm/checkpoint.safetensors: the checkpoint is of a "
                                             "run of 40 steps, this one has 2") &&
                                 Catch::Contains("--steps 40"));
  CHECK(folderHashes(out) == before);
  CHECK_FALSE(fs::exists(out.string() + ".runs/cgae"));
  test::removeBundle(out);
}

TEST_CASE("train pipeline: mcm without an ae part is refused and writes nothing",
          "[stage_training]") {
  const fs::path out = freshDir("no_ae");
  const auto r = test::runCommand(trainCommand("mcm", out, "--steps 2"));
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output,
             Catch::Contains("has no 'ae' part") && Catch::Contains("run `xmogen train ae"));
  CHECK_FALSE(fs::exists(out));
  CHECK_FALSE(fs::exists(out.string() + ".runs"));
}

TEST_CASE("train pipeline: the text encoder's and the CGAE's losses fall", "[stage_training]") {
  const fs::path out = freshDir("losses");
  const StageRunResult text = trainStage(test::tinyStageRun("textenc", out, 150));
  const auto [text_first, text_last] = firstAndLastLoss(text.run_dir / "log.jsonl");
  WARN("textenc loss " << text_first << " -> " << text_last);
  CHECK(text_last < 0.5 * text_first);
  const StageRunResult cgae = trainStage(test::tinyStageRun("cgae", out, 60));
  const auto [cgae_first, cgae_last] = firstAndLastLoss(cgae.run_dir / "log.jsonl");
  WARN("cgae loss " << cgae_first << " -> " << cgae_last);
  CHECK(cgae_last < 0.5 * cgae_first);
  const Bundle bundle = Bundle::open(out);
  CHECK(bundle.hasPart("textenc"));
  CHECK(bundle.hasPart("cgae"));
  CHECK(bundle.vocabulary().at("tokens").size() > 10);
  test::removeBundle(out);
}

TEST_CASE("train pipeline: the AE's loss falls by half", "[stage_training]") {
  const fs::path out = freshDir("ae_loss");
  const StageRunResult r = trainStage(test::tinyStageRun("ae", out, 150));
  const auto [first, last] = firstAndLastLoss(r.run_dir / "log.jsonl");
  WARN("ae loss " << first << " -> " << last);
  CHECK(last < 0.5 * first);
  test::removeBundle(out);
}

TEST_CASE("train pipeline: a SIGKILLed `xmogen train ae` resumes to the same weights",
          "[stage_training][resume]") {
  constexpr int kSteps = 150;  // tiny: checkpoint every 50 steps, a log line every 10
  const fs::path ref = freshDir("resume_ref");
  const auto reference = test::runCommand(trainCommand("ae", ref, "--steps 150 --seed 9"));
  INFO(reference.output);
  REQUIRE(reference.exit_code == 0);

  const fs::path out = freshDir("resume_killed");
  const fs::path checkpoint = stageRunDir(out, "ae") / "checkpoint.safetensors";
  const std::string command = trainCommand("ae", out, "--steps 150 --seed 9");
  const int killed_at = runUntilCheckpointThenKill(command, checkpoint, 50);
  REQUIRE(killed_at < kSteps);                     // really interrupted
  CHECK_FALSE(fs::exists(out / "manifest.json"));  // the bundle is written at the end only

  // Only the same run continues: another seed, step count or dataset is refused before any
  // training, naming what differs, and the checkpoint is left for the right resume.
  const std::string saved = readFile(checkpoint);
  const auto other_seed =
      test::runCommand(trainCommand("ae", out, "--steps 150 --seed 5 --resume"));
  CHECK(other_seed.exit_code == 1);
  CHECK_THAT(other_seed.output, Catch::Contains("seed '9'") && Catch::Contains("'5'"));
  const auto other_steps =
      test::runCommand(trainCommand("ae", out, "--steps 300 --seed 9 --resume"));
  CHECK(other_steps.exit_code == 1);
  CHECK_THAT(other_steps.output, Catch::Contains("--steps 150"));
  const fs::path other_data = freshDir("resume_other_data");
  fs::copy(test::aeTestZoo().dir(), other_data, fs::copy_options::recursive);
  {
    // The same clips and splits, other feature statistics (a last mantissa bit).
    const std::string mean = readFile(other_data / "stats" / "mean.npy");
    std::string changed = mean;
    changed[changed.size() - 1] ^= 0x01;
    writeFileAtomically(other_data / "stats" / "mean.npy", changed);
  }
  const auto other = test::runCommand(std::string(XMOGEN_XMOGEN_EXE) + " train ae --data " +
                                      other_data.string() + " --config tiny --threads 1 --out " +
                                      out.string() + " --steps 150 --seed 9 --resume");
  CHECK(other.exit_code == 1);
  CHECK_THAT(other.output, Catch::Contains("checkpoint's run had data"));
  fs::remove_all(other_data);
  CHECK(readFile(checkpoint) == saved);

  const auto resumed = test::runCommand(trainCommand("ae", out, "--steps 150 --seed 9 --resume"));
  INFO(resumed.output);
  REQUIRE(resumed.exit_code == 0);
  CHECK_THAT(resumed.output, Catch::Contains("resumed at " + std::to_string(killed_at)));
  const double diff =
      maxDifference(Bundle::open(ref).tensors("ae"), Bundle::open(out).tensors("ae"));
  WARN("CLI resume after SIGKILL at step " << killed_at << ": max weight difference " << diff);
  CHECK(diff <= 1e-6);
  const auto log = test::readRunLog(stageRunDir(out, "ae") / "log.jsonl");
  REQUIRE(log.size() == kSteps / 10);
  for (size_t i = 0; i < log.size(); ++i) CHECK(log[i].at("step") == int(10 * (i + 1)));
  test::removeBundle(ref);
  test::removeBundle(out);
}

TEST_CASE("train pipeline: a SIGKILLed `xmogen train gen` resumes to the same weights",
          "[stage_training][resume][gen]") {
  // The gen stage resumes more state than the AE's: the EMA, the batch generator, the length
  // estimator and its generator, on top of a cache of latents rebuilt from the frozen AE.
  const fs::path base = freshDir("gen_resume_base");
  for (const char* stage : {"textenc", "ae", "mcm"})
    trainStage(test::tinyStageRun(stage, base, 20));
  const fs::path ref = freshDir("gen_resume_ref"), out = freshDir("gen_resume_killed");
  fs::copy(base, ref);
  fs::copy(base, out);
  const std::string args = "--steps 150 --seed 9";
  const auto reference = test::runCommand(trainCommand("gen", ref, args));
  INFO(reference.output);
  REQUIRE(reference.exit_code == 0);

  const fs::path checkpoint = stageRunDir(out, "gen") / "checkpoint.safetensors";
  const std::string command = trainCommand("gen", out, args);
  const int killed_at = runUntilCheckpointThenKill(command, checkpoint, 50);
  REQUIRE(killed_at < 150);

  const auto resumed = test::runCommand(trainCommand("gen", out, args + " --resume"));
  INFO(resumed.output);
  REQUIRE(resumed.exit_code == 0);
  for (const char* part : {"gen", "length"}) {
    const double diff =
        maxDifference(Bundle::open(ref).tensors(part), Bundle::open(out).tensors(part));
    WARN("gen stage resumed after SIGKILL at step " << killed_at << ": part " << part
                                                    << " max weight difference " << diff);
    CHECK(diff <= 1e-6);
  }
  test::removeBundle(base);
  test::removeBundle(ref);
  test::removeBundle(out);
}

TEST_CASE("train pipeline: the generator's flow loss falls by half", "[stage_training][gen]") {
  const fs::path out = freshDir("gen_loss");
  trainStage(test::tinyStageRun("textenc", out, 20));
  trainStage(test::tinyStageRun("ae", out, 60));
  trainStage(test::tinyStageRun("mcm", out, 20));
  const StageRunResult gen = trainStage(test::tinyStageRun("gen", out, 150));
  const auto lines = test::readRunLog(gen.run_dir / "log.jsonl");
  REQUIRE(lines.size() == 15);
  const double first = lines.front().at("flow").get<double>();
  const double last = lines.back().at("flow").get<double>();
  WARN("gen flow loss " << first << " -> " << last << ", length CE "
                        << lines.front().at("length_ce").get<double>() << " -> "
                        << lines.back().at("length_ce").get<double>());
  CHECK(last < 0.5 * first);
  const Bundle bundle = Bundle::open(out);
  for (const char* part : {"textenc", "ae", "mcm", "gen", "length"}) CHECK(bundle.hasPart(part));
  // The bundle ships the generator's EMA, not its last weights.
  const TensorMap checkpoint =
      tensorsFromSafetensors(SafetensorsFile::read(gen.run_dir / "checkpoint.safetensors"));
  TensorMap ema, live;
  for (const auto& [name, t] : checkpoint) {
    if (name.rfind("ema/gen/", 0) == 0) ema[name.substr(8)] = t;
    if (name.rfind("model/gen/", 0) == 0) live[name.substr(10)] = t;
  }
  const TensorMap shipped = bundle.tensors("gen");
  CHECK(maxDifference(shipped, ema) == 0);
  CHECK(maxDifference(shipped, live) > 0);
  test::removeBundle(out);
}

TEST_CASE("train pipeline: `train all` runs every stage in order into one bundle",
          "[stage_training][all]") {
  const fs::path out = freshDir("all");
  const auto r = test::runCommand(trainCommand("all", out, "--steps 20 --seed 2"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const Bundle bundle = Bundle::open(out);
  for (const std::string& stage : trainStages()) {
    INFO(stage);
    CHECK(bundle.hasPart(stage));
    CHECK(bundle.manifest().at("stages").at(stage).at("steps") == 20);
    CHECK(test::readRunLog(stageRunDir(out, stage) / "log.jsonl").size() ==
          2);  // tiny logs every 10
  }
  CHECK(bundle.hasPart("length"));  // the length estimator trains with gen
  CHECK(bundle.manifest().at("length_range").at("min_tokens").get<int>() >= 1);
  // The order is the dependency order: each stage's line comes after the one it needs.
  CHECK(r.output.find("train ae:") < r.output.find("train mcm:"));
  CHECK(r.output.find("train mcm:") < r.output.find("train gen:"));
  CHECK(r.output.find("train textenc:") < r.output.find("train gen:"));
  test::removeBundle(out);
}

}  // namespace xmogen
