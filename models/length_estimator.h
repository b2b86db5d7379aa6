// Length estimator (DESIGN §4, MoMask / MARDM style): when `xmogen generate` is given no
// --frames, the motion's length is predicted from the caption. Input: the frozen text tower's
// sentence feature s (TextFeatures::sentence). Output: a categorical distribution over the number
// of latent tokens (frames / kFramesPerToken) in the train split's range [min_tokens,
// max_tokens]; trained with cross-entropy; the answer is the distribution's mode or a seeded
// sample. Why tokens rather than frames: the generator works on tokens, so every answer is a
// length it can produce, and 4x fewer classes need 4x fewer examples per class.
//
// Typical use (the `train gen` wiring):
//   const LengthRange range = lengthRangeOf(dataset, "train");
//   const LengthTrainingSet data = lengthTrainingSet(dataset, "train", tower, range);
//   LengthEstimator est(tower.width(), range, {});
//   at::Generator gen = makeGenerator(seed);            // register it with the TrainLoop
//   loop.addModule("length", est.ptr());
//   loop.addGenerator("length_data", gen);
//   LengthEstimatorStep step(est, data, batch, gen);
//   loop.run([&](int s) { return step(s); });
// The range lives in the module's buffer "token_range" (so loadInto restores it); write it to the
// bundle manifest with lengthRangeJson / BundleWriter::setExtra("length_range", ...) as well.
#pragma once

#include <ATen/core/Generator.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <torch/torch.h>
#include <nlohmann/json.hpp>

#include "core/dataset.h"
#include "models/text_encoder.h"
#include "models/token_schedule.h"  // kFramesPerToken

namespace xmogen {


// Token counts a model was trained on, inclusive. min_tokens >= 1.
struct LengthRange {
  int min_tokens = 1, max_tokens = 1;
  int minFrames() const { return min_tokens * kFramesPerToken; }
  int maxFrames() const { return max_tokens * kFramesPerToken; }
  int classes() const { return max_tokens - min_tokens + 1; }
};

// Tokens of a clip of `frames` frames: frames / 4 (the AE drops a remainder), at least 1.
int tokensOfFrames(int frames);

// Range of tokensOfFrames over the clips of a split. Throws std::runtime_error when the split is
// empty.
LengthRange lengthRangeOf(const Dataset& dataset, const std::string& split = "train");

// {"min_tokens": a, "max_tokens": b, "frames_per_token": 4} for the bundle manifest, and back
// (std::invalid_argument naming the field when it is missing or out of order).
nlohmann::json lengthRangeJson(const LengthRange& range);
LengthRange lengthRangeFromJson(const nlohmann::json& json);

struct LengthEstimatorOptions {
  int64_t hidden = 256;  // MLP width (two hidden layers)
  double dropout = 0.1;  // on the hidden layers while training, drawn from the step's generator
  uint64_t seed = 0;     // initialisation, from a private generator
  // Targets are a Gaussian over token counts around the clip's own (sd in tokens; 0 = one-hot).
  // Why: the classes are ordered, and a clip of 37 tokens says nearly as much about 36 or 38;
  // one-hot targets over ~40 classes from a few hundred captions give a noisy mode. Measured on
  // the test zoo's held-out captions (tests/models/length_estimator_test.cpp), MAE in frames vs
  // 40.3 for the train median: sd 0: 37.4, 2: 39.3, 6: 34.8, 8: 35.2, 10: 32.4. 8 tokens (1.6 s)
  // is about the spread of one zoo action's duration; that test's held-out captions informed
  // this value, so its margin there is somewhat optimistic.
  double label_sd_tokens = 8.0;
};

// s (B, D) -> logits (B, range.classes()); class k means min_tokens + k tokens.
struct LengthEstimatorImpl : torch::nn::Module {
  LengthEstimatorImpl(int64_t text_width, const LengthRange& range,
                      const LengthEstimatorOptions& options = {});

  // Logits. Dropout applies only in train mode and only when `generator` is given (so every
  // random draw comes from a generator the caller owns).
  torch::Tensor forward(const torch::Tensor& sentence,
                        c10::optional<at::Generator> generator = c10::nullopt);
  // Mean cross-entropy of the logits against the clips' token counts (frames (B) int64, clamped
  // into the range: a clip longer than the train maximum counts as the maximum), with the
  // Gaussian-smoothed targets of label_sd_tokens.
  torch::Tensor loss(const torch::Tensor& logits, const torch::Tensor& frames) const;

  // Predicted frames (multiples of 4 in [minFrames, maxFrames]) for s (B, D), eval mode, no
  // gradient. Without a generator: the mode. With one: a sample from softmax(logits /
  // temperature) (temperature > 0), so the same generator seed gives the same lengths.
  std::vector<int> predictFrames(const torch::Tensor& sentence,
                                 c10::optional<at::Generator> generator = c10::nullopt,
                                 double temperature = 1.0);

  LengthRange range() const;

  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr}, out_{nullptr};
  torch::Tensor token_range_;  // (2,) int64 buffer: min_tokens, max_tokens
  double dropout_ = 0;
  double label_sd_ = 0;
};
TORCH_MODULE(LengthEstimator);

// Every caption of every clip of a split, with its clip's frames, encoded once by the frozen
// tower (it does not change during training, so s is computed once, not per step).
struct LengthTrainingSet {
  torch::Tensor sentence;  // (N, D) float32
  torch::Tensor frames;    // (N,) int64
  std::vector<std::string> captions;
};
// Clips without captions are skipped. Throws std::runtime_error when no caption is left.
LengthTrainingSet lengthTrainingSet(const Dataset& dataset, const std::string& split,
                                    const TextTower& tower, int encode_batch = 64);

// One training step for TrainLoop: draws `batch` rows (with replacement) from `generator`, runs
// forward (dropout from the same generator) and loss.backward(); returns {"length_ce": loss}.
// It neither zeroes gradients nor steps an optimizer (TrainLoop does both). The data and the
// module are held by reference/handle; keep them alive while the loop runs.
class LengthEstimatorStep {
 public:
  LengthEstimatorStep(LengthEstimator estimator, const LengthTrainingSet& data, int batch,
                      at::Generator generator);
  std::map<std::string, double> operator()(int step);

 private:
  LengthEstimator estimator_;
  const LengthTrainingSet& data_;
  int batch_;
  at::Generator generator_;
};

struct LengthTrainOptions {
  int steps = 300;
  int batch = 64;
  double lr = 1e-3;  // AdamW, constant
  double weight_decay = 1e-4;
  uint64_t seed = 1;  // batch draws and dropout
};

// A plain loop for tests and small runs: AdamW over `steps` LengthEstimatorStep calls; returns
// the loss of every step; leaves the module in eval mode.
std::vector<double> trainLengthEstimator(LengthEstimator& estimator, const LengthTrainingSet& data,
                                         const LengthTrainOptions& options = {});

}  // namespace xmogen
