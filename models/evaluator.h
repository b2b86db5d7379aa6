// The text-motion matching model that judges generated motion (DESIGN §5, issue 5): a motion
// encoder and a text encoder into one embedding space, trained contrastively on the train split
// of a dataset, separately from the generator (own architecture, own seed, own vocabulary built
// from the train captions, own feature normalisation computed from the train clips; never the
// generator's text encoder weights). R-precision, FID, MM-Dist and Diversity are computed on its
// embeddings.
//
// Architecture (T2M's evaluator, sized for a CPU):
//   motion  76-d features of core/motion_features.h, normalised by the evaluator's own statistics
//           -> Conv1d k3 -> two stride-2 Conv1d stages (each with a dilated residual conv), so
//           T/4 tokens -> [tokens; bidirectional GRU over the valid tokens (packed: padding never
//           enters the backward direction)] -> masked mean and max over time -> LayerNorm ->
//           Linear -> D (config.motion_gru false: no GRU, the tokens alone);
//   text    word ids (models/tokenizer.h splitting and WordNet lemmas, vocabulary of the train
//           captions) -> own embedding -> [embedding; bidirectional GRU (packed)] -> masked mean
//           and max -> LayerNorm -> Linear -> D.
// The mean says what a clip (caption) is about on the whole; the max keeps short events (a jump,
// a rare word) that the mean dilutes.
//
// Embeddings are L2-normalised inside (unit vectors): the InfoNCE loss trains cosine similarity,
// and on unit vectors the Euclidean distance the metrics use, sqrt(2 - 2 cos), ranks exactly as
// the cosine does. Distances therefore lie in [0, 2]; FID and MM-Dist are on that scale, not on
// T2M's.
//
// Clips longer than config.max_rows feature rows (max_rows + 1 frames) are cropped to their
// central max_rows rows before embedding (training crops them at random).
//
// Config validity rules (loadEvaluatorConfig refuses anything else, naming the file and field):
//  1. every width, step count, batch and max_rows/max_words is a positive integer; max_rows is a
//     multiple of 4 (two stride-2 stages), batch >= 2 (a contrastive batch needs negatives);
//  2. lr, weight_decay, grad_clip are finite and >= 0; temperature is in (0, 1];
//  3. no unknown section or field.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "core/feature_stats.h"
#include "core/motion_clip.h"
#include "models/tokenizer.h"

namespace xmogen {

struct EvaluatorConfig {
  std::string name;
  int dim = 256;              // D: width of the shared embedding space
  int max_rows = 200;         // feature rows seen at once (200 rows = 201 frames = 10 s at 20 fps)
  int motion_channels = 128;  // convolution width
  int motion_hidden = 128;    // GRU width per direction
  // false: the pooled convolution features alone (several times cheaper on a CPU; the tiny config
  // uses it so that tests train in seconds).
  bool motion_gru = true;
  int word_dim = 128;             // word embedding width
  int text_hidden = 128;          // GRU width per direction
  int max_words = 48;             // captions are cut to this many words
  int min_word_count = 1;         // train words seen fewer times resolve to a synonym or <unk>
  double temperature = 0.07;      // initial InfoNCE temperature (logits = cos / temperature)
  bool learn_temperature = true;  // learned as a log scale, capped at 1/0.01 as in CLIP
  // Training (models/trainer.h TrainLoop): AdamW, linear warm-up then cosine to lr/10.
  int batch = 64;
  double lr = 1e-3;
  int warmup_steps = 100;
  double weight_decay = 0.01;
  double grad_clip = 1.0;
  int log_every = 50;
  int checkpoint_every = 500;
  int steps = 3000;
};

// Throws std::runtime_error "<where>: <field>: <problem>".
EvaluatorConfig parseEvaluatorConfig(const std::string& json_text, const std::string& where);
EvaluatorConfig loadEvaluatorConfig(const std::filesystem::path& path);
// resources/configs/evaluator-NAME.json ("tiny" | "default"); an unknown name lists those that
// exist.
EvaluatorConfig builtinEvaluatorConfig(const std::string& name);
std::string evaluatorConfigJson(const EvaluatorConfig& config);

// The two towers and the temperature, one module so that one bundle part holds all of it.
// Not called MotionEncoder/TextEncoder: those names exist in this library (one definition rule).
struct EvaluatorNetImpl : torch::nn::Module {
  EvaluatorNetImpl(const EvaluatorConfig& config, int64_t vocab_size);
  // x: (B, T, 76) normalised features, zero past each clip's end, T a multiple of 4;
  // lengths: (B) int64 rows per clip, 1..T. Returns (B, D), unit rows.
  torch::Tensor embedMotion(const torch::Tensor& x, const torch::Tensor& lengths);
  // ids: (B, L) int64 (Vocabulary::kPad past each caption's end); lengths: (B) int64 words, >= 1.
  torch::Tensor embedText(const torch::Tensor& ids, const torch::Tensor& lengths);
  // Symmetric InfoNCE over matching rows; `same_caption` (B, B) bool marks pairs i != j whose
  // caption strings are identical: they are not negatives and are left out of both softmaxes.
  torch::Tensor loss(const torch::Tensor& text, const torch::Tensor& motion,
                     const torch::Tensor& same_caption);
  double temperature() const;

  torch::nn::Conv1d motion_input_{nullptr};
  torch::nn::ModuleList motion_stages_{nullptr};
  torch::nn::GRU motion_gru_{nullptr};
  torch::nn::LayerNorm motion_norm_{nullptr};
  torch::nn::Linear motion_output_{nullptr};
  torch::nn::Embedding words_{nullptr};
  torch::nn::GRU text_gru_{nullptr};
  torch::nn::LayerNorm text_norm_{nullptr};
  torch::nn::Linear text_output_{nullptr};
  torch::Tensor log_scale_;  // logits = exp(log_scale) * cosine
  bool learn_temperature_ = true;
};
TORCH_MODULE(EvaluatorNet);

// Motion features of clips as one padded batch for EvaluatorNet::embedMotion (T rounded up to a
// multiple of 4). Each tensor is (rows, 76), already normalised and cropped.
struct MotionTensorBatch {
  torch::Tensor x;        // (B, T, 76)
  torch::Tensor lengths;  // (B) int64
};
MotionTensorBatch collateMotions(const std::vector<torch::Tensor>& rows);
// Token id lists as one padded batch for EvaluatorNet::embedText (empty lists get one <unk>).
struct WordBatch {
  torch::Tensor ids;      // (B, L) int64
  torch::Tensor lengths;  // (B) int64
};
WordBatch collateWords(const std::vector<std::vector<int64_t>>& ids);

// A trained evaluator, read from a bundle folder written by trainEvaluator
// (models/evaluator_training.h): manifest.json with "kind": "evaluator", its config, vocabulary
// and normalisation statistics, and evaluator.safetensors. Loading checks the manifest, every
// file's size and sha256 and every tensor's presence and shape (models/bundle.h rules).
// Copies share the weights; embedding is thread-compatible, not thread-safe.
class Evaluator {
 public:
  // Throws std::runtime_error naming `dir` and what is wrong.
  static Evaluator open(const std::filesystem::path& dir);
  // An untrained-or-just-trained net in memory (training writes its bundle through this too).
  Evaluator(EvaluatorConfig config, Tokenizer tokenizer, FeatureStats stats, EvaluatorNet net);

  int dim() const { return config_.dim; }
  const EvaluatorConfig& config() const { return config_; }
  const Tokenizer& tokenizer() const { return tokenizer_; }
  const FeatureStats& stats() const { return stats_; }
  EvaluatorNet net() const { return net_; }

  // (N, D) float32 unit rows, no grad, eval mode, in batches of 64. Clips need >= 2 frames
  // (std::invalid_argument naming the clip's index otherwise); longer than max_rows + 1 frames:
  // the central max_rows feature rows.
  torch::Tensor embedMotions(const std::vector<MotionClip>& clips) const;
  // (N, D) float32 unit rows; captions follow models/tokenizer.h's rules (std::invalid_argument
  // naming the caption's index otherwise) and are cut to max_words words.
  torch::Tensor embedTexts(const std::vector<std::string>& captions) const;

  // A clip's normalised, centrally cropped (rows, 76) features (what embedMotions feeds the net).
  torch::Tensor motionRows(const MotionClip& clip) const;

 private:
  EvaluatorConfig config_;
  Tokenizer tokenizer_;
  FeatureStats stats_;
  EvaluatorNet net_{nullptr};
};

}  // namespace xmogen
