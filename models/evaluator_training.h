// Training of the evaluator (models/evaluator.h) behind `xmogen train evaluator`.
//
// Data: every clip of the dataset's train split with at least one caption and two frames,
// encoded to features once and normalised with statistics computed here from those clips (the
// evaluator's own, not the dataset's stats/ files nor a generator bundle's); the vocabulary is
// built from the same clips' captions.
//
// A step draws `batch` distinct clips (all of them when the split is smaller), one caption of
// each at random, and a random window of max_rows rows of clips longer than that; the loss is
// the symmetric InfoNCE of EvaluatorNet::loss with identical caption strings masked as false
// negatives. Every draw of step s comes from a generator seeded by (seed, s), so a step depends on
// nothing but s and the weights, and --resume is exact at the same thread count.
//
// The loop is models/trainer.h's TrainLoop (AdamW, linear warm-up then cosine to a tenth,
// gradient clipping, a JSONL log, atomic checkpoints every checkpoint_every steps, exact resume);
// its run folder is OUT.runs/evaluator/{checkpoint.safetensors,log.jsonl}, next to the bundle.
// At the end the bundle OUT is written atomically (models/bundle.h BundleWriter): manifest.json
// with "kind": "evaluator", the config, vocabulary, statistics, training record (command line,
// seed, steps, threads, data folder, git commit) and evaluator.safetensors.
//
// Refusals (std::invalid_argument / std::runtime_error, nothing written): unknown config, missing
// dataset, a train split with fewer than two usable clips, --out holding something that is not an
// evaluator bundle, --resume without a checkpoint or with one past the run's steps.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

namespace xmogen {

struct EvaluatorTrainOptions {
  std::filesystem::path data, out;
  std::string config = "default";  // resources/configs/evaluator-NAME.json
  int steps = 0;                   // 0: the config's train.steps
  bool resume = false;
  int threads = 0;  // 0: defaultTrainThreads()
  uint64_t seed = 0;
  std::string command_line;  // recorded in the manifest
};

// `progress` is called after every step with the completed step count, the total and the running
// (exponentially averaged) loss.
void trainEvaluator(const EvaluatorTrainOptions& options,
                    const std::function<void(int step, int total, double loss)>& progress = {});

// OUT.runs/evaluator: the run folder of a bundle at OUT.
std::filesystem::path evaluatorRunDir(const std::filesystem::path& out);

}  // namespace xmogen
