// Contrastive pre-training of the text encoder against motion (DESIGN §4: "pre-trained
// contrastively against motion on the train split, then frozen").
//
// A small motion encoder (1D convolutions over the 76-d normalised features of a whole clip,
// two stride-2 stages, then the masked mean and the masked max over time, LayerNorm, Linear: the
// mean says what the clip does on the whole, the max catches short events such as a jump that
// the mean dilutes; on a 160-clip zoo at the tiny size, seed 7, the loss after 150 steps was 1.79
// with the mean alone and 1.24 with both) and the text encoder's sentence feature s are
// projected into one space of width D and L2-normalised; the loss is the symmetric InfoNCE of
// CLIP: cross-entropy of the (B, B) cosine-similarity matrix scaled by a learnable temperature,
// text->motion and motion->text, averaged. Each step draws B distinct train clips and one of each
// clip's captions at random.
//
// After training every parameter is frozen (requires_grad false, eval mode): the generator only
// reads s and W.
#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "core/dataset.h"
#include "models/model_config.h"
#include "models/text_encoder.h"
#include "models/tokenizer.h"

namespace xmogen {

// Clips longer than this many feature rows are cropped at random during training, and from the
// start when embedding (10.2 s at 20 fps: the longest HumanML3D clips fit).
constexpr int64_t kMaxPretrainRows = 204;

// Not called MotionEncoder: motion_ae.h has one in this namespace, and two classes of one name in
// one library break the one-definition rule (one vtable and destructor win at link time).
struct ClipMotionEncoderImpl : torch::nn::Module {
  // channels: convolution width; width: output width (the text encoder's).
  ClipMotionEncoderImpl(int64_t channels, int64_t width);
  // x: (B, T, 76) normalised features, zero past each clip's end; lengths: (B) int64 rows per
  // clip, 1..T. Returns (B, width), not normalised.
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& lengths);

  torch::nn::Conv1d input_{nullptr};
  torch::nn::ModuleList stages_{nullptr};
  torch::nn::LayerNorm pool_norm_{nullptr};
  torch::nn::Linear output_{nullptr};
};
TORCH_MODULE(ClipMotionEncoder);

// The two towers and the temperature, as one module so a checkpoint holds all of it.
struct TextMotionModelImpl : torch::nn::Module {
  TextMotionModelImpl(const TextEncoderConfig& config, int64_t vocab_size);
  // L2-normalised embeddings, (B, D).
  torch::Tensor embedText(const torch::Tensor& ids, const torch::Tensor& padding);
  torch::Tensor embedMotion(const torch::Tensor& x, const torch::Tensor& lengths);
  // Symmetric InfoNCE over a batch of matching pairs (row i of each is one pair).
  torch::Tensor loss(const torch::Tensor& text_embedding, const torch::Tensor& motion_embedding);

  TextEncoder text_{nullptr};
  torch::nn::Linear text_projection_{nullptr};
  ClipMotionEncoder motion_{nullptr};
  torch::Tensor log_scale_;  // logits = exp(log_scale) * cosine; CLIP's init 1/0.07, capped at 100
};
TORCH_MODULE(TextMotionModel);

// A split's clips as normalised features with their captions, read once.
struct MotionTextSet {
  std::vector<std::string> ids;
  std::vector<torch::Tensor> features;             // (rows, 76) float32, normalised
  std::vector<std::vector<std::string>> captions;  // at least one per clip
};
// Clips without captions or with fewer than two frames are skipped. Throws std::runtime_error
// when the split has no usable clip.
MotionTextSet loadMotionTextSet(const Dataset& dataset, const std::string& split,
                                const FeatureStats& stats);

struct TextPretrainOptions {
  int batch = 0;          // 0 = config.train.batch, capped at the number of train clips
  double lr = 0;          // 0 = config.train.lr
  int warmup_steps = -1;  // -1 = config.train.warmup_steps
  // Called after every step (step counts from 1); returning false stops training early.
  std::function<bool(int step, double loss)> on_step;
};

struct TextPretrainResult {
  Tokenizer tokenizer;
  TextMotionModel model{nullptr};  // frozen
  std::vector<double> losses;      // one per step
  double seconds_per_step = 0;
};

// What pre-training samples from, prepared once (pretrainTextEncoder and the training pipeline
// of models/stage_training.h share it): the vocabulary of the train captions, the train clips
// and every caption tokenised. Throws std::runtime_error when fewer than two clips are usable.
struct TextPretrainData {
  Tokenizer tokenizer;
  MotionTextSet set;
  std::vector<std::vector<std::vector<int64_t>>> tokens;  // [clip][caption] token ids
};
TextPretrainData prepareTextPretrain(const Dataset& dataset, const ModelConfig& config);

// One contrastive batch: `batch` distinct clips (a partial Fisher-Yates shuffle of `order`, which
// holds every clip index once) with one random caption each, all drawn from `rng`; returns the
// symmetric InfoNCE loss with the model in training mode, not yet backwarded.
torch::Tensor textPretrainLoss(TextMotionModel& model, const TextPretrainData& data, int64_t batch,
                               std::mt19937_64& rng, std::vector<int64_t>& order);

// Builds the vocabulary from the train captions (config.text.min_word_count), trains for `steps`
// AdamW steps (config.train: lr with linear warm-up, weight decay, gradient clipping) and
// freezes the model. The same dataset, config, steps and seed give the same weights and losses
// (at a fixed number of threads). Throws std::invalid_argument for steps < 1.
TextPretrainResult pretrainTextEncoder(const Dataset& dataset, const ModelConfig& config, int steps,
                                       uint64_t seed, const TextPretrainOptions& options = {});

// Text->motion retrieval in the style of R-precision: the set's clips are shuffled (seeded) into
// batches of `batch_size` (the last partial batch is dropped unless it is the only one); each
// clip's first caption ranks the batch's clips by cosine similarity; top-k accuracy is the
// fraction of captions whose own clip is among the k best. Chance is k / batch_size.
struct RetrievalScore {
  double top_k_accuracy = 0;
  double chance = 0;
  int queries = 0;
  int batch_size = 0;
};
RetrievalScore textToMotionRetrieval(TextMotionModel model, const Tokenizer& tokenizer,
                                     const MotionTextSet& set, int batch_size, int k,
                                     uint64_t seed);

// The frozen text side of a pre-training result, ready for the generator.
TransformerTextTower textTowerOf(const TextPretrainResult& result);

}  // namespace xmogen
