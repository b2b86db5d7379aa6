// Data-parallel stage training (models/stage_training.h): two ranks of trainStage, as two
// processes on loopback, train one AE into one bundle with bit-identical weights on both ranks
// and a falling loss, and refuse to resume from checkpoints of different steps; the stages that
// cannot split their batch are refused before any rendezvous; each rank draws its own stream.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "models/bundle.h"
#include "models/distributed.h"
#include "models/evaluator_training.h"
#include "models/stage_training.h"
#include "models/tensor_file.h"
#include "models/train_stage_jobs.h"
#include "tests/models/child_process.h"
#include "tests/models/tiny_stage_run.h"
#include "tests/test_paths.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace xmogen {
namespace {

constexpr int kAeSteps = 120;

// The entries of a checkpoint under model/ (the trained weights).
TensorMap checkpointWeights(const fs::path& path) {
  TensorMap out;
  for (const auto& [name, t] : loadTensors(path))
    if (name.rfind("model/", 0) == 0) out[name] = t;
  return out;
}

std::vector<double> loggedLosses(const fs::path& log) {
  std::vector<double> out;
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) out.push_back(json::parse(line).at("loss").get<double>());
  return out;
}

// Restores WORLD_SIZE as it was when the test began.
struct WorldSizeOverride {
  explicit WorldSizeOverride(const char* value) {
    if (const char* v = std::getenv("WORLD_SIZE")) before = v;
    ::setenv("WORLD_SIZE", value, 1);
  }
  ~WorldSizeOverride() {
    if (before)
      ::setenv("WORLD_SIZE", before->c_str(), 1);
    else
      ::unsetenv("WORLD_SIZE");
  }
  std::optional<std::string> before;
};

}  // namespace

// One rank: trains the AE into XMOGEN_DDP_STAGE_OUT; with XMOGEN_DDP_STAGE_RESUME, resumes it to
// kAeSteps + 10. Exits non-zero (Catch2's failed test) when trainStage throws.
TEST_CASE("train pipeline: data-parallel stage rank child", "[.ddp_stage_child]") {
  const char* out = std::getenv("XMOGEN_DDP_STAGE_OUT");
  if (!out) return;
  const bool resume = std::getenv("XMOGEN_DDP_STAGE_RESUME") != nullptr;
  StageRunOptions o = test::tinyStageRun("ae", out, resume ? kAeSteps + 10 : kAeSteps);
  o.resume = resume;
  trainStage(o);
}

namespace {

// Starts the two ranks and returns their exit codes (-2: killed after two minutes).
std::vector<int> runTwoRanks(const fs::path& out, bool resume) {
  const std::string port = std::to_string(test::freeLoopbackPort());
  std::vector<pid_t> ranks;
  for (int r = 0; r < 2; ++r) {
    std::map<std::string, std::string> env{{"RANK", std::to_string(r)},
                                           {"WORLD_SIZE", "2"},
                                           {"MASTER_ADDR", "127.0.0.1"},
                                           {"MASTER_PORT", port},
                                           {"XMOGEN_DDP_STAGE_OUT", out.string()}};
    if (resume) env["XMOGEN_DDP_STAGE_RESUME"] = "1";
    ranks.push_back(test::spawnSelf("train pipeline: data-parallel stage rank child", env));
  }
  std::vector<int> codes;
  for (pid_t p : ranks) codes.push_back(test::waitChildFor(p, std::chrono::minutes(2)));
  return codes;
}

}  // namespace

TEST_CASE("train pipeline: two data-parallel ranks train the AE into one bundle",
          "[stage_training][distributed]") {
  if (!DistributedContext::available()) {
    WARN("SKIPPED: built without the gloo headers (libgloo-dev); c10d Gloo unavailable");
    return;
  }
  const fs::path out = test::freshBundlePath("stage_ddp_ae");
  CHECK(runTwoRanks(out, false) == std::vector<int>{0, 0});

  const Bundle bundle = Bundle::open(out);
  REQUIRE(bundle.hasPart("ae"));
  CHECK(bundle.manifest().at("stages").at("ae").at("ranks") == 2);
  const fs::path run = stageRunDir(out, "ae");
  // Each rank checkpoints its own state; the weights must be the same to the bit, or the ranks
  // have drifted apart (an all-reduce missed, a rank's own optimizer step).
  const TensorMap r0 = checkpointWeights(run / "checkpoint.safetensors");
  const TensorMap r1 = checkpointWeights(run / "checkpoint.rank1.safetensors");
  REQUIRE(!r0.empty());
  REQUIRE(r0.size() == r1.size());
  double diff = 0;
  for (const auto& [name, t] : r0)
    diff = std::max(diff, (t - r1.at(name)).abs().max().item<double>());
  CHECK(diff == 0);
  // Only rank 0 logs; the loss falls as in one process (stage_training_test: half in 150 steps).
  const std::vector<double> losses = loggedLosses(run / "log.jsonl");
  REQUIRE(losses.size() >= 2);
  WARN("data-parallel ae loss " << losses.front() << " -> " << losses.back());
  CHECK(losses.back() < 0.6 * losses.front());

  // A rank 1 checkpoint of another step (here a one-process run's at step 50, as a rank killed
  // between the two saves would leave): both ranks refuse to resume, neither hangs.
  const fs::path other = test::freshBundlePath("stage_ddp_other");
  trainStage(test::tinyStageRun("ae", other, 50));
  fs::copy_file(stageRunDir(other, "ae") / "checkpoint.safetensors",
                run / "checkpoint.rank1.safetensors", fs::copy_options::overwrite_existing);
  const std::vector<int> resumed = runTwoRanks(out, true);
  CHECK(resumed[0] > 0);  // exited with an error, not killed by the two-minute guard (-2)
  CHECK(resumed[1] > 0);
  test::removeBundle(other);
  test::removeBundle(out);
}

TEST_CASE(
    "train pipeline: each data-parallel rank draws its own stream, rank 0 the one-process one",
    "[stage_training][distributed]") {
  const uint64_t stream = stageSeed(3, "ae");
  CHECK(rankStream(stream, 0) == stream);
  CHECK(rankStream(stream, 1) != stream);
  CHECK(rankStream(stream, 2) != rankStream(stream, 1));
}

TEST_CASE(
    "train pipeline: textenc, cgae and the evaluator refuse WORLD_SIZE above 1, writing nothing",
    "[stage_training][distributed]") {
  const fs::path out = test::freshBundlePath("stage_ddp_refused");
  const WorldSizeOverride world("2");
  for (const std::string stage : {"textenc", "cgae"}) {
    INFO(stage);
    CHECK_THROWS_WITH(trainStage(test::tinyStageRun(stage, out, 5)),
                      Catch::Contains("stage " + stage + " trains in one process only") &&
                          Catch::Contains("WORLD_SIZE is 2"));
  }
  EvaluatorTrainOptions e;
  e.data = test::aeTestZoo().dir();
  e.out = out;
  e.config = "tiny";
  e.steps = 5;
  e.threads = 1;
  CHECK_THROWS_WITH(trainEvaluator(e), Catch::Contains("evaluator trains in one process only"));
  StageRunOptions vq = test::tinyStageRun("ae", out, 5);
  vq.variant = "ae_vq";
  CHECK_THROWS_WITH(trainStage(vq), Catch::Contains("stage ae with ae.bottleneck vq trains in one "
                                                    "process only"));
  CHECK_FALSE(fs::exists(out));
  CHECK_FALSE(fs::exists(out.string() + ".runs"));
}

}  // namespace xmogen
