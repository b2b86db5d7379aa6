#include "models/text_encoder.h"

#include <cmath>
#include <stdexcept>

namespace xmogen {

namespace {

std::string shapeOf(const torch::Tensor& t) {
  std::string s = "(";
  for (int64_t i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  return s + ")";
}

// The fixed sinusoidal table of "Attention is all you need": no parameters to train, and any
// position up to max_words has an encoding even if training captions were shorter.
torch::Tensor sinusoidalPositions(int64_t length, int64_t width) {
  torch::Tensor pe = torch::zeros({length, width});
  auto a = pe.accessor<float, 2>();
  for (int64_t p = 0; p < length; ++p)
    for (int64_t i = 0; i < width; i += 2) {
      const double freq = std::exp(-std::log(10000.0) * static_cast<double>(i) / width);
      a[p][i] = static_cast<float>(std::sin(p * freq));
      if (i + 1 < width) a[p][i + 1] = static_cast<float>(std::cos(p * freq));
    }
  return pe;
}

}  // namespace

TextBlockImpl::TextBlockImpl(int64_t width, int64_t heads, double dropout) {
  norm1_ = register_module("norm1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({width})));
  norm2_ = register_module("norm2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({width})));
  attention_ = register_module(
      "attention", torch::nn::MultiheadAttention(
                       torch::nn::MultiheadAttentionOptions(width, heads).dropout(dropout)));
  fc1_ = register_module("fc1", torch::nn::Linear(width, 4 * width));
  fc2_ = register_module("fc2", torch::nn::Linear(4 * width, width));
  dropout_ = register_module("dropout", torch::nn::Dropout(dropout));
}

torch::Tensor TextBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& padding) {
  // LibTorch's MultiheadAttention takes (L, B, D).
  const torch::Tensor h = norm1_(x).transpose(0, 1);
  torch::Tensor attended =
      std::get<0>(attention_(h, h, h, padding, /*need_weights=*/false)).transpose(0, 1);
  torch::Tensor y = x + dropout_(attended);
  return y + dropout_(fc2_(torch::gelu(fc1_(norm2_(y)))));
}

TextEncoderImpl::TextEncoderImpl(const TextEncoderConfig& config, int64_t vocab_size)
    : config_(config), vocab_size_(vocab_size) {
  if (vocab_size <= Vocabulary::kNumSpecial)
    throw std::invalid_argument("text encoder: expected a vocabulary with words (size > " +
                                std::to_string(Vocabulary::kNumSpecial) + "), got size " +
                                std::to_string(vocab_size));
  if (config.width <= 0 || config.heads <= 0 || config.layers <= 0 || config.max_words <= 0 ||
      config.width % config.heads != 0)
    throw std::invalid_argument(
        "text encoder: expected positive width, heads, layers, max_words with width divisible "
        "by heads, got width " +
        std::to_string(config.width) + ", heads " + std::to_string(config.heads));
  const int64_t d = config.width;
  token_ = register_module(
      "token", torch::nn::Embedding(
                   torch::nn::EmbeddingOptions(vocab_size, d).padding_idx(Vocabulary::kPad)));
  // N(0, 1), on the scale of the sinusoidal positions (|pe| <= 1) so neither drowns the other
  // at the start; the <pad> row stays zero (it is masked out anyway, zero keeps it inert).
  {
    torch::NoGradGuard no_grad;
    token_->weight.normal_(0.0, 1.0);
    token_->weight[Vocabulary::kPad].zero_();
  }
  sentence_token_ = register_parameter("sentence_token", torch::randn({1, 1, d}) * 0.02);
  positions_ = register_buffer("positions", sinusoidalPositions(config.max_words + 1, d));
  blocks_ = register_module("blocks", torch::nn::ModuleList());
  for (int i = 0; i < config.layers; ++i)
    blocks_->push_back(TextBlock(d, config.heads, config.dropout));
  final_norm_ =
      register_module("final_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({d})));
}

TextFeatures TextEncoderImpl::forward(const torch::Tensor& ids, const torch::Tensor& padding) {
  if (ids.dim() != 2 || ids.scalar_type() != torch::kInt64)
    throw std::invalid_argument("text encoder: expected ids of shape (B, L) int64, got " +
                                shapeOf(ids));
  if (!padding.defined() || padding.sizes() != ids.sizes() || padding.scalar_type() != torch::kBool)
    throw std::invalid_argument("text encoder: expected a bool padding mask of shape " +
                                shapeOf(ids) + ", got " +
                                (padding.defined() ? shapeOf(padding) : std::string("none")));
  const int64_t batch = ids.size(0), length = ids.size(1);
  if (batch < 1 || length < 1 || length > config_.max_words)
    throw std::invalid_argument("text encoder: expected 1 <= L <= max_words (" +
                                std::to_string(config_.max_words) + ") and B >= 1, got " +
                                shapeOf(ids));
  if (ids.min().item<int64_t>() < 0 || ids.max().item<int64_t>() >= vocab_size_)
    throw std::invalid_argument("text encoder: expected ids in [0, " + std::to_string(vocab_size_) +
                                ")");
  if (padding.all(1).any().item<bool>())
    throw std::invalid_argument("text encoder: every caption needs at least one word");

  const int64_t d = config_.width;
  torch::Tensor x = token_(ids) + positions_.slice(0, 1, length + 1).unsqueeze(0);
  torch::Tensor cls =
      (sentence_token_ + positions_.slice(0, 0, 1).unsqueeze(0)).expand({batch, 1, d});
  x = torch::cat({cls, x}, 1);
  // The sentence token is never padding, so every query has a key to attend to.
  const torch::Tensor key_padding =
      torch::cat({torch::zeros({batch, 1}, torch::kBool), padding}, 1);
  for (const auto& block : *blocks_) x = block->as<TextBlock>()->forward(x, key_padding);
  x = final_norm_(x);

  TextFeatures out;
  out.sentence = x.select(1, 0);
  out.words = x.slice(1, 1).masked_fill(padding.unsqueeze(-1), 0.0);
  out.padding = padding;
  return out;
}

void freezeModule(torch::nn::Module& module) {
  for (torch::Tensor& p : module.parameters()) p.set_requires_grad(false);
  module.eval();
}

TransformerTextTower::TransformerTextTower(Tokenizer tokenizer, TextEncoder encoder)
    : tokenizer_(std::move(tokenizer)), encoder_(std::move(encoder)) {
  if (encoder_->vocabSize() != tokenizer_.vocabulary().size())
    throw std::invalid_argument(
        "text tower: the encoder was built for " + std::to_string(encoder_->vocabSize()) +
        " tokens but the vocabulary has " + std::to_string(tokenizer_.vocabulary().size()));
  if (tokenizer_.maxWords() > encoder_->config().max_words)
    throw std::invalid_argument(
        "text tower: the tokenizer keeps up to " + std::to_string(tokenizer_.maxWords()) +
        " words but the encoder has positions for " + std::to_string(encoder_->config().max_words));
}

TextFeatures TransformerTextTower::encode(const std::vector<std::string>& captions) const {
  const TokenizedBatch batch = tokenizer_.encodeBatch(captions);
  torch::NoGradGuard no_grad;
  TextEncoder encoder = encoder_;  // a holder copy shares the module but is not const
  const bool was_training = encoder->is_training();
  encoder->eval();
  TextFeatures f = encoder->forward(batch.ids, batch.padding);
  if (was_training) encoder->train();
  return f;
}

}  // namespace xmogen
