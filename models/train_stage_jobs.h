// Internal to the training pipeline (models/stage_training.h): what each stage trains, how one
// step goes, and which bundle parts it writes. Shared by `xmogen train` and `xmogen bench train`
// so the benchmark times the very step that training runs.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "core/dataset.h"
#include "models/bundle.h"
#include "models/model_config.h"
#include "models/trainer.h"

namespace xmogen {

struct StageInputs {
  const Dataset* dataset = nullptr;
  // What normalises the dataset's features: its own statistics unless fine-tuning, where they
  // are the init bundle's (models/stage_init.h). Null: the dataset's.
  const FeatureStats* stats = nullptr;
  const ModelConfig* config = nullptr;
  uint64_t seed = 0;
  int steps = 1;
  // Upstream parts (mcm: ae; gen: textenc, ae, mcm); may be null when nothing is needed.
  const Bundle* bundle = nullptr;
  // Benchmarks: randomly initialised upstream parts instead of the bundle's.
  bool random_upstream = false;
  // Data parallel (stage_training.h): this process's rank; config->train.batch is then this
  // rank's share of the step's batch.
  int rank = 0;
};

struct StageJob {
  // Trained modules, in TrainLoop order (checkpointed; EMA'd when ema_decay > 0).
  std::vector<std::pair<std::string, std::shared_ptr<torch::nn::Module>>> modules;
  // Generators whose state the step carries from one step to the next (checkpointed).
  std::vector<std::pair<std::string, at::Generator>> generators;
  StepFunction step;  // forward + backward of one batch; all randomness from (seed, step)
  int samples_per_step = 0;
  // Stage-specific changes to the config's loop options (learning rate, EMA).
  std::function<void(TrainLoopOptions&)> tune;
  // Adds the stage's part(s) and manifest fields; the modules already hold the weights to ship
  // (EMA copied in where enabled).
  std::function<void(BundleWriter&)> write;
  std::shared_ptr<void> keep_alive;  // data the step function reads
};

StageJob makeStageJob(const std::string& stage, const StageInputs& inputs);
// inputs.stats, or the dataset's own statistics.
FeatureStats featureStatsOf(const StageInputs& inputs);
// models/train_stage_gen.cpp
StageJob genStageJob(const StageInputs& inputs);

// A per-step seed stream: independent of every other step and stage.
uint64_t stageSeed(uint64_t seed, const std::string& stage);
// Rank `rank`'s own copy of a data stream's seed: rank 0 keeps `stream` (so one process and rank
// 0 draw alike), the others get independent streams, so the ranks' shares are different samples.
uint64_t rankStream(uint64_t stream, int rank);

}  // namespace xmogen
