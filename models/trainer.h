// Training-loop machinery shared by every stage (textenc, cgae, ae, mcm, gen): AdamW with linear
// warm-up then cosine decay, gradient clipping, an EMA of the trained modules, a JSONL log,
// progress through a callback, atomic checkpoints every N steps and an exact --resume.
//
// A stage plugs in a step function: it samples its batch (from generators the loop knows of),
// runs forward and backward (loss.backward()) and returns its scalar losses for logging. The loop
// owns everything around it: the learning rate, zero_grad, the gradient all-reduce of data
// parallel runs, clipping, the optimizer step, EMA, logs and checkpoints.
//
//   TrainLoop loop(TrainLoopOptions::fromConfig(config.train, steps, run_dir, resume));
//   loop.addModule("ae", ae);            // trained, checkpointed, EMA'd
//   loop.addGenerator("data", data_gen);  // a sampling generator whose state resumes
//   loop.onProgress([&](const TrainProgress& p) { bar.update(p); });
//   loop.run([&](int step) { ...; loss.backward(); return {{"loss", loss.item<double>()}}; });
//
// Exactness of --resume rests on three things: every random draw of the step function comes from
// torch's default CPU generator or a registered generator/state (all saved in the checkpoint);
// the step function depends on nothing but `step` and that state; and the thread count is the
// same (parallel reductions sum in a thread-dependent order).
#pragma once

#include <ATen/core/Generator.h>

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "models/model_config.h"
#include "models/tensor_file.h"

namespace xmogen {

class DistributedContext;

// Learning rate at a (0-based) step: linear from peak/warmup to peak over `warmup_steps`, then
// cosine from peak down to peak * min_fraction at `total_steps`.
struct LrSchedule {
  double peak = 2e-4;
  int warmup_steps = 0;
  int total_steps = 1;
  double min_fraction = 0.0;
  double at(int step) const;
};

// Exponential moving average of a module's parameters (buffers are copied as they are, so that
// BatchNorm statistics follow the live model). The effective decay warms up as
// min(decay, (1 + n) / (10 + n)) after n updates, so short runs are not dominated by the
// initial weights.
class Ema {
 public:
  Ema(const torch::nn::Module& module, double decay);
  void update(const torch::nn::Module& module);
  const TensorMap& tensors() const { return shadow_; }
  int64_t updates() const { return updates_; }
  // Checkpoint restore; refuses missing tensors or wrong shapes naming `where`.
  void load(const TensorMap& tensors, int64_t updates, const std::string& where);
  // Writes the averaged weights into a module of the same architecture (for bundles).
  void copyTo(torch::nn::Module& module) const;

 private:
  double decay_;
  int64_t updates_ = 0;
  TensorMap shadow_;
  std::vector<std::string> parameter_names_;
};

struct TrainLoopOptions {
  int total_steps = 1000;
  LrSchedule lr;
  double weight_decay = 0.01;
  double beta1 = 0.9, beta2 = 0.99;
  double grad_clip = 1.0;       // max global L2 norm of the gradients; <= 0: no clipping
  double ema_decay = 0.0;       // 0: no EMA
  int log_every = 50;           // JSONL line + logged progress every N steps (and the last)
  int checkpoint_every = 1000;  // <= 0: only at the end
  // Holds checkpoint.safetensors (checkpoint.rankR.safetensors for ranks > 0) and log.jsonl.
  std::filesystem::path run_dir;
  bool resume = false;  // continue from run_dir's checkpoint (refused when there is none)
  // Recorded in every checkpoint and compared on resume (models/train_resume.h).
  std::map<std::string, std::string> identity;
  DistributedContext* distributed = nullptr;  // not owned; null: one process

  static TrainLoopOptions fromConfig(const TrainConfig& train, int total_steps,
                                     std::filesystem::path run_dir, bool resume);
};

// What a progress bar shows. Rates are over the steps since the last log line.
struct TrainProgress {
  int step = 0;  // completed steps
  int total_steps = 0;
  double lr = 0;
  double steps_per_s = 0;
  double eta_s = 0;
  double elapsed_s = 0;                          // training time including the runs before a resume
  std::map<std::string, double> running_losses;  // exponential average, ~log_every steps
  bool logged = false;                           // true on steps that also wrote a JSONL line
};

// "loss 0.0123  grad_norm 0.81": the running losses in name order, for a progress line.
std::string formatRunningLosses(const TrainProgress& progress);

// Intra-op threads for training: all cores but one, which is left to the batch prefetch thread
// (models/batch_prefetcher.h has the measurements); at least 1. Call torch::set_num_threads with
// it unless the user asked for a count.
int defaultTrainThreads();

using StepFunction = std::function<std::map<std::string, double>(int step)>;
using ProgressCallback = std::function<void(const TrainProgress&)>;

class TrainLoop {
 public:
  explicit TrainLoop(TrainLoopOptions options);
  ~TrainLoop();

  // A trained module: its parameters go to AdamW, its parameters and buffers (and EMA when
  // ema_decay > 0) into checkpoints. Names are unique and contain no '/'.
  void addModule(const std::string& name, std::shared_ptr<torch::nn::Module> module);
  // A generator the step function samples from (torch's default CPU generator is always saved).
  void addGenerator(const std::string& name, at::Generator generator);
  // Any other state to resume (a core Rng, a curriculum counter): saved as a tensor.
  void addState(const std::string& name, std::function<torch::Tensor()> save,
                std::function<void(const torch::Tensor&)> load);
  void onProgress(ProgressCallback callback) { progress_ = std::move(callback); }

  // Runs from step 0 (or the checkpoint's step with resume) to total_steps. The step function
  // gets 0-based steps. Throws what the step function throws; the last checkpoint stays valid.
  void run(const StepFunction& step);

  // The step the run starts from after a resume (valid after run() began; 0 without resume).
  int startStep() const { return start_step_; }
  const Ema* ema(const std::string& module) const;
  torch::optim::AdamW& optimizer();
  std::filesystem::path checkpointPath() const;
  std::filesystem::path logPath() const { return options_.run_dir / "log.jsonl"; }

 private:
  struct NamedState {
    std::string name;
    std::function<torch::Tensor()> save;
    std::function<void(const torch::Tensor&)> load;
  };
  void buildOptimizer();
  void saveCheckpoint(int completed_steps, double elapsed_s);
  int loadCheckpoint(double* elapsed_s);
  void trimLog(int completed_steps);
  std::vector<torch::Tensor> parameters() const;

  TrainLoopOptions options_;
  std::vector<std::pair<std::string, std::shared_ptr<torch::nn::Module>>> modules_;
  std::map<std::string, std::unique_ptr<Ema>> emas_;
  std::vector<NamedState> states_;
  std::unique_ptr<torch::optim::AdamW> optimizer_;
  ProgressCallback progress_;
  int start_step_ = 0;
};

}  // namespace xmogen
