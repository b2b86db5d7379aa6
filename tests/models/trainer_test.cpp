#include "models/trainer.h"

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/safetensors.h"
#include "models/tensor_file.h"
#include "tests/models/checkpoint_kill.h"
#include "tests/models/child_process.h"
#include "tests/models/run_log.h"

using xmogen::test::checkpointStep;

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

constexpr int kSteps = 60;
constexpr int kCheckpointEvery = 20;

// A small MLP with dropout, so the default generator's state matters for an exact resume.
struct TinyNet : torch::nn::Module {
  TinyNet() {
    fc1 = register_module("fc1", torch::nn::Linear(4, 32));
    drop = register_module("drop", torch::nn::Dropout(0.1));
    fc2 = register_module("fc2", torch::nn::Linear(32, 1));
  }
  torch::Tensor forward(const torch::Tensor& x) { return fc2(drop(torch::tanh(fc1(x)))); }
  torch::nn::Linear fc1{nullptr}, fc2{nullptr};
  torch::nn::Dropout drop{nullptr};
};

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("xmogen_trainer_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

struct TinyResult {
  TensorMap weights, ema;
  int start_step = 0;
};

// The regression run of the resume test: y = tanh(x·w) on 256 fixed samples, batches of 16
// drawn by a registered sampling generator. slow_ms lets a parent kill it mid-run.
TinyResult trainTiny(const fs::path& dir, bool resume, int slow_ms = 0,
                     std::vector<TrainProgress>* progress = nullptr) {
  torch::set_num_threads(1);
  torch::manual_seed(11);
  auto net = std::make_shared<TinyNet>();
  at::Generator data_init = at::make_generator<at::CPUGeneratorImpl>(5);
  const torch::Tensor x = torch::randn({256, 4}, data_init);
  const torch::Tensor y =
      torch::tanh(x.matmul(torch::tensor({0.5f, -1.0f, 1.0f, 0.3f}))).unsqueeze(1);
  at::Generator sampler = at::make_generator<at::CPUGeneratorImpl>(99);

  TrainLoopOptions o;
  o.total_steps = kSteps;
  o.lr = {3e-2, 10, kSteps, 0.1};
  o.ema_decay = 0.9;
  o.grad_clip = 1.0;
  o.log_every = 10;
  o.checkpoint_every = kCheckpointEvery;
  o.run_dir = dir;
  o.resume = resume;
  TrainLoop loop(o);
  loop.addModule("net", net);
  loop.addGenerator("data", sampler);
  if (progress) loop.onProgress([&](const TrainProgress& p) { progress->push_back(p); });
  loop.run([&](int step) {
    if (slow_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(slow_ms));
    const torch::Tensor idx = torch::randint(0, 256, {16}, sampler);
    const torch::Tensor loss =
        torch::mse_loss(net->forward(x.index_select(0, idx)), y.index_select(0, idx));
    loss.backward();
    return std::map<std::string, double>{{"loss", loss.item<double>()}};
  });
  TinyResult r;
  r.weights = moduleTensors(*net);
  r.ema = loop.ema("net")->tensors();
  r.start_step = loop.startStep();
  return r;
}

double maxDifference(const TensorMap& a, const TensorMap& b) {
  double m = 0;
  for (const auto& [name, t] : a) m = std::max(m, (t - b.at(name)).abs().max().item<double>());
  return m;
}

}  // namespace

TEST_CASE("trainer: warm-up is linear, then cosine decays to the floor", "[trainer]") {
  const LrSchedule s{1e-3, 10, 110, 0.1};
  CHECK(s.at(0) == Approx(1e-4));
  CHECK(s.at(4) == Approx(5e-4));
  CHECK(s.at(9) == Approx(1e-3));
  CHECK(s.at(10) == Approx(1e-3));
  CHECK(s.at(60) == Approx(1e-3 * (0.1 + 0.9 * 0.5)));
  CHECK(s.at(110) == Approx(1e-4));
  for (int i = 10; i < 110; ++i) CHECK(s.at(i + 1) <= s.at(i));
}

TEST_CASE("trainer: EMA follows the warmed-up decay and copies buffers", "[trainer]") {
  torch::nn::BatchNorm1d bn(2);
  Ema ema(*bn, 0.5);
  torch::NoGradGuard no_grad;
  const torch::Tensor w0 = bn->weight.clone();
  bn->weight.fill_(3.0);
  bn->running_mean.fill_(7.0);
  ema.update(*bn);  // decay min(0.5, 1/10) = 0.1
  CHECK(torch::allclose(ema.tensors().at("weight"), 0.1 * w0 + 0.9 * 3.0));
  CHECK(torch::equal(ema.tensors().at("running_mean"), bn->running_mean));
  CHECK(ema.updates() == 1);
  torch::nn::BatchNorm1d other(2);
  ema.copyTo(*other);
  CHECK(torch::equal(other->weight, ema.tensors().at("weight")));
}

TEST_CASE("trainer: the loop lowers the loss, logs every N steps and reports progress",
          "[trainer]") {
  const fs::path dir = freshDir("loop");
  std::vector<TrainProgress> progress;
  trainTiny(dir, false, 0, &progress);
  const auto log = test::readRunLog(dir / "log.jsonl");
  REQUIRE(log.size() == kSteps / 10);
  for (size_t i = 0; i < log.size(); ++i) {
    CHECK(log[i]["step"] == int(10 * (i + 1)));
    for (const char* key : {"lr", "loss", "grad_norm", "steps_per_s", "elapsed_s"})
      CHECK(log[i].contains(key));
    CHECK(log[i]["steps_per_s"].get<double>() > 0);
  }
  CHECK(log.back()["loss"].get<double>() < 0.5 * log.front()["loss"].get<double>());
  REQUIRE(progress.size() == size_t(kSteps));
  CHECK(progress.back().step == kSteps);
  CHECK(progress.back().eta_s == 0);
  CHECK(progress[30].eta_s > 0);
  CHECK(progress[30].running_losses.count("loss"));
  CHECK_THAT(formatRunningLosses(progress[30]),
             Catch::StartsWith("grad_norm ") && Catch::Contains("  loss "));
  CHECK(progress[9].logged);
  CHECK_FALSE(progress[10].logged);
  CHECK(checkpointStep(dir / "checkpoint.safetensors") == kSteps);
  fs::remove_all(dir);
}

TEST_CASE("trainer: gradients are clipped to the configured global norm", "[trainer]") {
  torch::manual_seed(3);
  auto lin = torch::nn::Linear(3, 2);
  TrainLoopOptions o;
  o.total_steps = 2;
  o.grad_clip = 0.5;
  o.run_dir = freshDir("clip");
  TrainLoop loop(o);
  loop.addModule("lin", lin.ptr());
  double reported = 0;
  loop.onProgress([&](const TrainProgress& p) { reported = p.running_losses.at("grad_norm"); });
  loop.run([&](int) {
    (lin->forward(torch::ones({4, 3})).sum() * 100).backward();
    return std::map<std::string, double>{};
  });
  double norm_sq = 0;
  for (const auto& p : lin->parameters()) norm_sq += p.grad().pow(2).sum().item<double>();
  CHECK(reported > 10);                                    // the norm before clipping
  CHECK(std::sqrt(norm_sq) == Approx(0.5).epsilon(1e-4));  // what the optimizer saw
  fs::remove_all(o.run_dir);
}

TEST_CASE("trainer: resume without a checkpoint is refused naming the file", "[trainer]") {
  TrainLoopOptions o;
  o.total_steps = 3;
  o.run_dir = freshDir("noresume");
  o.resume = true;
  TrainLoop loop(o);
  loop.addModule("lin", torch::nn::Linear(2, 2).ptr());
  CHECK_THROWS_WITH(
      loop.run([](int) { return std::map<std::string, double>{}; }),
      Catch::Contains("checkpoint.safetensors") && Catch::Contains("no checkpoint to resume from"));
  fs::remove_all(o.run_dir);
}

// The child half of the resume test: trains slowly in XMOGEN_TRAIN_CHILD_DIR until killed.
TEST_CASE("trainer: resume child", "[.resume_child]") {
  const char* dir = std::getenv("XMOGEN_TRAIN_CHILD_DIR");
  if (!dir) return;
  trainTiny(dir, false, /*slow_ms=*/40);
}

TEST_CASE("trainer: a run killed with SIGKILL and resumed ends with the same weights",
          "[trainer][resume]") {
  const fs::path ref_dir = freshDir("resume_ref");
  const TinyResult reference = trainTiny(ref_dir, false);

  const fs::path dir = freshDir("resume_killed");
  const pid_t child =
      test::spawnSelf("trainer: resume child", {{"XMOGEN_TRAIN_CHILD_DIR", dir.string()}});
  // Kill right after the first checkpoint (step 20), while the child is training on.
  const bool saw_checkpoint = test::waitFor(
      [&] { return checkpointStep(dir / "checkpoint.safetensors") >= kCheckpointEvery; },
      std::chrono::seconds(60));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // a few steps past it
  ::kill(child, SIGKILL);
  CHECK(test::waitChild(child) == 128 + SIGKILL);
  REQUIRE(saw_checkpoint);
  const int killed_at = checkpointStep(dir / "checkpoint.safetensors");
  REQUIRE(killed_at < kSteps);  // really interrupted
  // The killed run logged past its checkpoint; the resumed log must not repeat those steps.
  // A kill inside writeFileAtomically leaves a temporary file; resuming tidies it away.
  writeFileAtomically(dir / "checkpoint.safetensors.tmp.999999", "partial");
  const TinyResult resumed = trainTiny(dir, true);
  CHECK_FALSE(fs::exists(dir / "checkpoint.safetensors.tmp.999999"));
  CHECK(resumed.start_step == killed_at);
  const double diff = maxDifference(reference.weights, resumed.weights);
  const double ema_diff = maxDifference(reference.ema, resumed.ema);
  WARN("resume after SIGKILL at step " << killed_at << ": max weight difference " << diff
                                       << ", EMA " << ema_diff);
  CHECK(diff <= 1e-6);
  CHECK(ema_diff <= 1e-6);
  const auto log = test::readRunLog(dir / "log.jsonl");
  REQUIRE(log.size() == kSteps / 10);
  for (size_t i = 0; i < log.size(); ++i) CHECK(log[i]["step"] == int(10 * (i + 1)));
  fs::remove_all(ref_dir);
  fs::remove_all(dir);
}
