// The training pipeline behind `xmogen train STAGE` and `xmogen bench train` (issue 4): one
// function per request, no LibTorch types in this header so the CLI files compile quickly.
//
// Stages, in the order `train all` runs them, with the bundle part each writes and needs:
//   textenc  contrastive text-encoder pre-training (text_pretrain.h)   -> textenc + vocabulary
//   cgae     species T-pose prior on the dataset's species table     -> cgae
//   ae       motion autoencoder on the train split (ae_training.h)    -> ae
//   mcm      bone lengths from the frozen AE's latents; needs ae      -> mcm
//   gen      stage-2 generator and length estimator; needs textenc,    -> gen, length
//            ae, mcm                                                     + length_range
// Every stage runs through TrainLoop (trainer.h): AdamW, warm-up + cosine, clipping, EMA (gen
// only: it is the part sampled from), a JSONL log, atomic checkpoints every
// config.train.checkpoint_every steps and an exact --resume. Run folders live next to the bundle,
// BUNDLE.runs/STAGE/{checkpoint.safetensors,log.jsonl}, so the bundle holds inference weights only.
//
// Exactness of --resume: every random draw of a step comes from a generator seeded by (seed,
// step) (batch_prefetcher.h stepGenerator) or from torch's default generator, which TrainLoop
// checkpoints; resumed runs must use the same --threads.
//
// After the last step the bundle at BUNDLE (if any) is re-written with this stage's part(s)
// replaced (BundleWriter::commit is atomic): the manifest carries the config, vocabulary, species
// table, feature statistics, and per stage the command line, seed, steps and git commit.
//
// Variants (issue 5): with StageRunOptions::variant the stage trains variantConfig(config,
// variant) (models/config_variants.h), a config named "BASE+VARIANT"; the stages a variant leaves
// alone can be copied from a trained bundle (models/variant_training.h).
//
// Fine-tuning (models/stage_init.h): with StageRunOptions::init, ae, mcm and gen start from
// that trained bundle's weights, normalise the data with its feature statistics and write its
// species table (with the dataset's new species added); a new --out starts as a copy of it.
//
// Data parallel (DESIGN §8): started as several processes with torchrun's variables (RANK,
// WORLD_SIZE, MASTER_ADDR, MASTER_PORT), the ae, mcm and gen stages split each step's batch
// evenly over the ranks, each drawing its share from its own stream (rank 0's is the one-process
// stream), and average the gradients (trainer.h, models/distributed.h); only rank 0 writes the
// bundle and the log, every rank its own checkpoint. textenc (InfoNCE, whose negatives are the
// whole batch), cgae (seconds of work) and a vq / rvq AE (its codebook is a buffer) are refused
// with WORLD_SIZE above 1; resumed ranks must all be at one step. On this 2-core
// machine two one-thread ranks ran 2.1-2.3x the steps/s of one one-thread process (README).
//
// Refusals (std::runtime_error / std::invalid_argument, nothing written): unknown stage or
// config or variant, missing or unreadable dataset, steps < 1, a bundle of another config, a
// missing upstream part ("run `xmogen train ae` first"), --resume without a checkpoint.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace xmogen {

// textenc, cgae, ae, mcm, gen.
// Inline: the CLI lists the stages in its help and usage errors also in a build without LibTorch.
inline const std::vector<std::string>& trainStages() {
  static const std::vector<std::string> stages{"textenc", "cgae", "ae", "mcm", "gen"};
  return stages;
}
// Bundle parts a stage needs before it can run (gen: textenc, ae, mcm).
std::vector<std::string> stagePrerequisites(const std::string& stage);
// BUNDLE.runs/STAGE
std::filesystem::path stageRunDir(const std::filesystem::path& bundle, const std::string& stage);

struct StageProgress {
  std::string stage;
  int step = 0;  // completed steps
  int total_steps = 0;
  int start_step = 0;  // > 0 after a resume
  double steps_per_s = 0;
  double eta_s = 0;
  std::string losses;  // "loss 0.123  grad_norm 0.8" (running averages)
};

struct StageRunOptions {
  std::string stage;
  std::filesystem::path data;      // dataset folder (core/dataset.h)
  std::string config = "default";  // built-in config name
  std::string variant;             // config_variants.h name; empty: the config itself
  std::filesystem::path from;      // --from: trained bundle of `config` (models/variant_training.h)
  std::filesystem::path init;      // --init: fine-tune from this bundle (models/stage_init.h)
  std::filesystem::path bundle;    // output bundle folder (created or updated)
  int steps = 0;                   // 0: config.train.STAGE_steps
  bool resume = false;
  int threads = 0;  // 0: defaultTrainThreads()
  uint64_t seed = 0;
  std::string command_line;  // recorded in the manifest
  std::function<void(const StageProgress&)> progress;
};

// This process's place among data-parallel ranks: {0, 1} when WORLD_SIZE is unset. The first
// call with WORLD_SIZE above 1 joins the rendezvous (blocks until every rank has; throws naming
// the variable that is missing or wrong, or that this build has no c10d Gloo); later calls and
// every stage of `train all` use the same process group.
struct DataParallelRank {
  int rank = 0, world = 1;
};
DataParallelRank dataParallelRank();
// Waits for every rank (nothing with one process).
void dataParallelBarrier();
// Throws std::invalid_argument "WHAT trains in one process only (WORLD_SIZE is N): WHY; ..." when
// WORLD_SIZE is above 1 (the refusal of textenc, cgae and the evaluator). Reads only the
// environment, so a refusal comes before any rendezvous and before anything is written.
void requireOneProcess(const std::string& what, const std::string& why);
// The refusal for one stage: textenc, cgae, and ae with a vq or rvq bottleneck (its codebook is a
// buffer that the gradient all-reduce does not keep equal across ranks).
void checkDataParallelStage(const std::string& stage, const std::string& ae_bottleneck);

struct StageRunResult {
  std::string stage;
  int steps = 0, start_step = 0;
  std::map<std::string, double> final_losses;  // running averages at the last step
  std::filesystem::path run_dir;
  // --init: the modules that started from the init's weights, and those that did not fit it
  // (name -> why), which trained from scratch.
  std::vector<std::string> initialised;
  std::map<std::string, std::string> fresh;
};

// Checks everything that can be checked without training (stage, config, dataset, steps, the
// bundle's config and parts, the checkpoint for --resume); throws the refusal. trainStage calls
// it first; `train all` calls it for the first stage before starting.
void checkStageRequest(const StageRunOptions& options);
// The --resume part of it: the stage's checkpoint exists and is not past the run's steps.
void checkResumable(const StageRunOptions& options);
StageRunResult trainStage(const StageRunOptions& options);

struct StageBenchOptions {
  std::string stage;
  std::string config = "default";
  std::filesystem::path data;  // empty: a small synthetic zoo in a temporary folder
  int threads = 0;             // 0: defaultTrainThreads()
  int warmup_steps = 3;
  int window_steps = 5;
  int windows = 5;
  uint64_t seed = 0;
};

struct StageBenchResult {
  int batch = 0;                     // samples per step
  std::vector<double> window_rates;  // samples/s of each timed window
  double samples_per_s = 0;          // median of the windows
  int threads = 0;
};

// Times the stage's real step (forward, backward, clip, AdamW) on random upstream parts: the
// speed does not depend on what the weights have learned. Nothing is written but a temporary
// run folder (and the synthetic zoo), removed afterwards.
StageBenchResult benchStage(const StageBenchOptions& options);

}  // namespace xmogen
