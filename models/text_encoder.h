// The text encoder of X-MoGen (DESIGN §4 "Text encoder"): caption ids -> a sentence feature s and
// word features W, which M-Trans cross-attends to as K, V = Proj([s; W]) with a padding mask.
//
// TextEncoder is a small pre-norm transformer: token embedding + sinusoidal positions, a learned
// sentence token prepended at position 0 (its output is s, so s needs no pooling rule and no
// vocabulary entry), `layers` blocks of self-attention (with the padding mask as key mask) and a
// GELU FFN of 4x width, a final LayerNorm. Padding never changes s or the W of real words: padded
// keys get zero attention weight and every block is position-wise otherwise.
//
// TextTower is the interface the generator sees: captions -> TextFeatures. Two implementations:
// TransformerTextTower (our tokenizer + TextEncoder, below) and TorchScriptTextTower (a user's
// exported tower, torchscript_text_tower.h).
#pragma once

#include <string>
#include <vector>

#include <torch/torch.h>

#include "models/model_config.h"
#include "models/tokenizer.h"

namespace xmogen {

struct TextFeatures {
  torch::Tensor sentence;  // s: (B, D) float32
  torch::Tensor words;     // W: (B, L, D) float32, zero at padding positions
  torch::Tensor padding;   // (B, L) bool, true at padding (PyTorch's key_padding_mask convention)
};

class TextTower {
 public:
  virtual ~TextTower() = default;
  // Feature width D.
  virtual int64_t width() const = 0;
  // Inference (no autograd graph). Throws std::invalid_argument for a bad caption, naming which.
  virtual TextFeatures encode(const std::vector<std::string>& captions) const = 0;
};

// One pre-norm transformer block: x + Attn(LN(x)), then x + FFN(LN(x)).
struct TextBlockImpl : torch::nn::Module {
  TextBlockImpl(int64_t width, int64_t heads, double dropout);
  // x: (B, L, D); padding: (B, L) bool, true = ignore as a key.
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& padding);

  torch::nn::LayerNorm norm1_{nullptr}, norm2_{nullptr};
  torch::nn::MultiheadAttention attention_{nullptr};
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr};
  torch::nn::Dropout dropout_{nullptr};
};
TORCH_MODULE(TextBlock);

struct TextEncoderImpl : torch::nn::Module {
  // Requires vocab_size > Vocabulary::kNumSpecial and a valid config (model_config.h rules);
  // std::invalid_argument otherwise.
  TextEncoderImpl(const TextEncoderConfig& config, int64_t vocab_size);

  // ids: (B, L) int64 with 1 <= L <= max_words, values in [0, vocab_size); padding: (B, L) bool,
  // true at padding; every row needs at least one word. std::invalid_argument naming the
  // mismatch otherwise. W and padding come back with the same L.
  TextFeatures forward(const torch::Tensor& ids, const torch::Tensor& padding);

  int64_t width() const { return config_.width; }
  int64_t vocabSize() const { return vocab_size_; }
  const TextEncoderConfig& config() const { return config_; }

  TextEncoderConfig config_;
  int64_t vocab_size_;
  torch::nn::Embedding token_{nullptr};
  torch::Tensor sentence_token_;  // (1, 1, D) learned; becomes s
  torch::Tensor positions_;       // (max_words + 1, D) sinusoidal, a buffer
  torch::nn::ModuleList blocks_{nullptr};
  torch::nn::LayerNorm final_norm_{nullptr};
};
TORCH_MODULE(TextEncoder);

// Sets requires_grad false on every parameter and switches to eval mode (no dropout): the frozen
// text side of stage 2 (DESIGN §4: pre-trained, then frozen).
void freezeModule(torch::nn::Module& module);

// The default text side: our tokenizer and a (usually pre-trained and frozen) TextEncoder.
class TransformerTextTower : public TextTower {
 public:
  // Requires the encoder's vocabulary size to match the tokenizer's (std::invalid_argument).
  TransformerTextTower(Tokenizer tokenizer, TextEncoder encoder);
  int64_t width() const override { return encoder_->width(); }
  // Runs the encoder in eval mode under NoGradGuard (its mode is restored afterwards, so do not
  // call this while another thread trains the same module).
  TextFeatures encode(const std::vector<std::string>& captions) const override;

  const Tokenizer& tokenizer() const { return tokenizer_; }
  TextEncoder encoder() const { return encoder_; }

 private:
  Tokenizer tokenizer_;
  TextEncoder encoder_;
};

}  // namespace xmogen
