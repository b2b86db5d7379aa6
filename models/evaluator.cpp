#include "models/evaluator.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/config_section.h"
#include "core/motion_features.h"
#include "core/species_table.h"
#include "models/bundle.h"
#include "models/vocabulary.h"

namespace xmogen {

namespace {

using nlohmann::json;
namespace nn = torch::nn;

// Two stride-2 stages: batches are padded to a multiple of 4 rows so that every clip's valid rows
// map onto whole tokens.
constexpr int64_t kTimeMultiple = 4;
constexpr int64_t kEmbedBatch = 64;

// Masked mean and max over time of (B, T, C) outputs whose first lengths[b] rows are valid.
torch::Tensor meanMaxPool(const torch::Tensor& h, const torch::Tensor& lengths) {
  const torch::Tensor mask =
      (torch::arange(h.size(1), torch::kInt64).unsqueeze(0) < lengths.unsqueeze(1))
          .unsqueeze(2);  // (B, T, 1)
  const torch::Tensor mean = (h * mask).sum(1) / lengths.unsqueeze(1).to(h.dtype());
  const torch::Tensor peak = h.masked_fill(mask.logical_not(), -1e4).amax(1);
  return torch::cat({mean, peak}, 1);
}

// A bidirectional GRU over the valid prefix of each row (packed: the backward direction starts at
// each sequence's own end, not at the padding).
torch::Tensor runPacked(nn::GRU& gru, const torch::Tensor& x, const torch::Tensor& lengths) {
  const auto packed = nn::utils::rnn::pack_padded_sequence(x, lengths, /*batch_first=*/true,
                                                           /*enforce_sorted=*/false);
  const auto out = std::get<0>(gru->forward_with_packed_input(packed));
  return std::get<0>(
      nn::utils::rnn::pad_packed_sequence(out, /*batch_first=*/true, 0.0, x.size(1)));
}

// Identity forward; backward hands on a contiguous gradient. LibTorch 1.13's CPU GELU backward
// is wrong when its incoming gradient is a non-contiguous view (zeros or values of 1e14 and more,
// measured here against the same gradient made contiguous), which is what a transpose after a
// GELU produces: the residual convolution stack below ends in a GELU and is then transposed.
struct ContiguousGradient : torch::autograd::Function<ContiguousGradient> {
  static torch::Tensor forward(torch::autograd::AutogradContext*, const torch::Tensor& x) {
    return x.clone();
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext*,
                                                 torch::autograd::variable_list grad) {
    return {grad[0].contiguous()};
  }
};

torch::Tensor unitRows(const torch::Tensor& x) {
  return nn::functional::normalize(x, nn::functional::NormalizeFuncOptions().dim(1));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Config

EvaluatorConfig parseEvaluatorConfig(const std::string& text, const std::string& where) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(where + ": not valid JSON: " + e.what());
  }
  if (!doc.is_object() || !doc.contains("name") || !doc["name"].is_string())
    throw std::runtime_error(where + ": name: expected the config's name as a string");
  static const std::set<std::string> kSections{"name", "embedding", "motion",
                                               "text", "loss",      "train"};
  for (const auto& [key, value] : doc.items())
    if (!kSections.count(key)) throw std::runtime_error(where + ": " + key + ": unknown section");
  EvaluatorConfig c;
  c.name = doc["name"].get<std::string>();
  {
    ConfigSection f(doc, "embedding", where);
    f.positive("dim", &c.dim).positive("max_rows", &c.max_rows);
    f.finish();
    if (c.max_rows % kTimeMultiple != 0)
      throw std::runtime_error(f.where() +
                               ".max_rows: must be a multiple of 4 (two stride-2 stages)");
  }
  {
    ConfigSection f(doc, "motion", where);
    f.positive("channels", &c.motion_channels).positive("hidden", &c.motion_hidden);
    f.boolean("gru", &c.motion_gru);
    f.finish();
  }
  {
    ConfigSection f(doc, "text", where);
    f.positive("word_dim", &c.word_dim).positive("hidden", &c.text_hidden);
    f.positive("max_words", &c.max_words).positive("min_word_count", &c.min_word_count);
    f.finish();
  }
  {
    ConfigSection f(doc, "loss", where);
    f.positiveAtMost("temperature", &c.temperature, 1.0);
    f.boolean("learn_temperature", &c.learn_temperature);
    f.finish();
  }
  {
    ConfigSection f(doc, "train", where);
    f.positive("batch", &c.batch).nonNegative("lr", &c.lr);
    f.positive("warmup_steps", &c.warmup_steps);
    f.nonNegative("weight_decay", &c.weight_decay);
    f.nonNegative("grad_clip", &c.grad_clip);
    f.positive("log_every", &c.log_every).positive("checkpoint_every", &c.checkpoint_every);
    f.positive("steps", &c.steps);
    f.finish();
    if (c.batch < 2)
      throw std::runtime_error(f.where() +
                               ".batch: expected at least 2 (a contrastive batch needs negatives)");
  }
  return c;
}

EvaluatorConfig loadEvaluatorConfig(const std::filesystem::path& path) {
  return parseEvaluatorConfig(readFile(path), path.string());
}

EvaluatorConfig builtinEvaluatorConfig(const std::string& name) {
  const auto dir = resourceDir() / "configs";
  const auto path = dir / ("evaluator-" + name + ".json");
  if (name.empty() || name.find('/') != std::string::npos || !std::filesystem::exists(path)) {
    std::string have;
    if (std::filesystem::is_directory(dir))
      for (const auto& e : std::filesystem::directory_iterator(dir)) {
        const std::string stem = e.path().stem().string();
        if (e.path().extension() == ".json" && stem.rfind("evaluator-", 0) == 0)
          have += " " + stem.substr(10);
      }
    throw std::runtime_error("unknown evaluator config '" + name + "' (have:" + have + ")");
  }
  return loadEvaluatorConfig(path);
}

std::string evaluatorConfigJson(const EvaluatorConfig& c) {
  const json j{
      {"name", c.name},
      {"embedding", {{"dim", c.dim}, {"max_rows", c.max_rows}}},
      {"motion",
       {{"channels", c.motion_channels}, {"hidden", c.motion_hidden}, {"gru", c.motion_gru}}},
      {"text",
       {{"word_dim", c.word_dim},
        {"hidden", c.text_hidden},
        {"max_words", c.max_words},
        {"min_word_count", c.min_word_count}}},
      {"loss", {{"temperature", c.temperature}, {"learn_temperature", c.learn_temperature}}},
      {"train",
       {{"batch", c.batch},
        {"lr", c.lr},
        {"warmup_steps", c.warmup_steps},
        {"weight_decay", c.weight_decay},
        {"grad_clip", c.grad_clip},
        {"log_every", c.log_every},
        {"checkpoint_every", c.checkpoint_every},
        {"steps", c.steps}}}};
  return j.dump();
}

// ---------------------------------------------------------------------------------------------
// The net

EvaluatorNetImpl::EvaluatorNetImpl(const EvaluatorConfig& c, int64_t vocab_size)
    : learn_temperature_(c.learn_temperature) {
  const int64_t ch = c.motion_channels;
  motion_input_ =
      register_module("motion_input", nn::Conv1d(nn::Conv1dOptions(kFeatureDim, ch, 3).padding(1)));
  motion_stages_ = register_module("motion_stages", nn::ModuleList());
  for (int i = 0; i < 2; ++i) {
    // Down-sample by 2, then a dilated residual convolution (wider receptive field per stage).
    motion_stages_->push_back(nn::Conv1d(nn::Conv1dOptions(ch, ch, 4).stride(2).padding(1)));
    motion_stages_->push_back(nn::Conv1d(nn::Conv1dOptions(ch, ch, 3).padding(2).dilation(2)));
  }
  int64_t pooled = 2 * ch;  // mean and max of the convolution features
  if (c.motion_gru) {
    motion_gru_ = register_module(
        "motion_gru",
        nn::GRU(nn::GRUOptions(ch, c.motion_hidden).batch_first(true).bidirectional(true)));
    pooled += 4 * c.motion_hidden;  // and of both GRU directions
  }
  motion_norm_ = register_module("motion_norm", nn::LayerNorm(nn::LayerNormOptions({pooled})));
  motion_output_ = register_module("motion_output", nn::Linear(pooled, c.dim));

  words_ = register_module(
      "words", nn::Embedding(nn::EmbeddingOptions(vocab_size, c.word_dim).padding_idx(0)));
  text_gru_ = register_module(
      "text_gru",
      nn::GRU(nn::GRUOptions(c.word_dim, c.text_hidden).batch_first(true).bidirectional(true)));
  // Pooled over [word embedding; both GRU directions]: the embeddings are a direct
  // bag-of-words path that learns in few steps, the GRU adds word order ("turns, then walks").
  const int64_t text_pooled = 2 * (c.word_dim + 2 * c.text_hidden);
  text_norm_ = register_module("text_norm", nn::LayerNorm(nn::LayerNormOptions({text_pooled})));
  text_output_ = register_module("text_output", nn::Linear(text_pooled, c.dim));

  // A buffer when fixed, so that the bundle holds the temperature either way.
  const torch::Tensor init = torch::full({1}, std::log(1.0 / c.temperature));
  log_scale_ = c.learn_temperature ? register_parameter("log_scale", init)
                                   : register_buffer("log_scale", init);
}

torch::Tensor EvaluatorNetImpl::embedMotion(const torch::Tensor& x, const torch::Tensor& lengths) {
  if (x.dim() != 3 || x.size(2) != kFeatureDim || x.size(1) % kTimeMultiple != 0)
    throw std::invalid_argument(
        "evaluator motion encoder: expected features (B, T, 76) with T a multiple of 4");
  torch::Tensor h = torch::gelu(motion_input_(x.transpose(1, 2)));  // (B, C, T)
  for (size_t i = 0; i < motion_stages_->size(); i += 2) {
    h = torch::gelu((*motion_stages_)[i]->as<nn::Conv1d>()->forward(h));
    h = h + torch::gelu((*motion_stages_)[i + 1]->as<nn::Conv1d>()->forward(h));
  }
  // ceil(length / 4) tokens after two halvings carry real frames.
  const torch::Tensor tokens = (lengths + kTimeMultiple - 1).div(kTimeMultiple, "floor");
  torch::Tensor seq = ContiguousGradient::apply(h).transpose(1, 2);  // (B, T/4, C)
  if (!motion_gru_.is_empty()) seq = torch::cat({seq, runPacked(motion_gru_, seq, tokens)}, 2);
  return unitRows(motion_output_(motion_norm_(meanMaxPool(seq, tokens))));
}

torch::Tensor EvaluatorNetImpl::embedText(const torch::Tensor& ids, const torch::Tensor& lengths) {
  if (ids.dim() != 2 || lengths.dim() != 1 || lengths.size(0) != ids.size(0))
    throw std::invalid_argument("evaluator text encoder: expected ids (B, L) and lengths (B)");
  const torch::Tensor embedded = words_(ids);
  const torch::Tensor seq = torch::cat({embedded, runPacked(text_gru_, embedded, lengths)}, 2);
  return unitRows(text_output_(text_norm_(meanMaxPool(seq, lengths))));
}

torch::Tensor EvaluatorNetImpl::loss(const torch::Tensor& text, const torch::Tensor& motion,
                                     const torch::Tensor& same_caption) {
  // CLIP caps the scale at 100 so the logits cannot grow without bound on an easy batch.
  const torch::Tensor scale = log_scale_.clamp_max(std::log(100.0)).exp();
  const torch::Tensor logits =
      (scale * text.matmul(motion.t())).masked_fill(same_caption, -1e4);  // (text, motion)
  const torch::Tensor labels = torch::arange(logits.size(0), torch::kInt64);
  return 0.5 * (nn::functional::cross_entropy(logits, labels) +
                nn::functional::cross_entropy(logits.t(), labels));
}

double EvaluatorNetImpl::temperature() const {
  return 1.0 / std::exp(std::min(log_scale_.item<double>(), std::log(100.0)));
}

MotionTensorBatch collateMotions(const std::vector<torch::Tensor>& rows) {
  int64_t longest = 1;
  for (const torch::Tensor& r : rows) longest = std::max(longest, r.size(0));
  const int64_t t = (longest + kTimeMultiple - 1) / kTimeMultiple * kTimeMultiple;
  const int64_t b = static_cast<int64_t>(rows.size());
  MotionTensorBatch out{torch::zeros({b, t, kFeatureDim}), torch::empty({b}, torch::kInt64)};
  auto len = out.lengths.accessor<int64_t, 1>();
  for (int64_t i = 0; i < b; ++i) {
    const torch::Tensor& r = rows[static_cast<size_t>(i)];
    if (r.dim() != 2 || r.size(0) < 1 || r.size(1) != kFeatureDim)
      throw std::invalid_argument("evaluator: motion " + std::to_string(i) +
                                  ": expected (rows >= 1, 76) features");
    out.x[i].slice(0, 0, r.size(0)).copy_(r);
    len[i] = r.size(0);
  }
  return out;
}

WordBatch collateWords(const std::vector<std::vector<int64_t>>& ids) {
  int64_t longest = 1;
  for (const auto& r : ids) longest = std::max<int64_t>(longest, static_cast<int64_t>(r.size()));
  const int64_t b = static_cast<int64_t>(ids.size());
  WordBatch out{torch::full({b, longest}, Vocabulary::kPad, torch::kInt64),
                torch::empty({b}, torch::kInt64)};
  auto id = out.ids.accessor<int64_t, 2>();
  auto len = out.lengths.accessor<int64_t, 1>();
  for (int64_t i = 0; i < b; ++i) {
    const auto& r = ids[static_cast<size_t>(i)];
    if (r.empty()) {
      id[i][0] = Vocabulary::kUnk;  // a GRU needs one step; the tokenizer never gives none
      len[i] = 1;
      continue;
    }
    for (size_t w = 0; w < r.size(); ++w) id[i][static_cast<int64_t>(w)] = r[w];
    len[i] = static_cast<int64_t>(r.size());
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Evaluator

Evaluator::Evaluator(EvaluatorConfig config, Tokenizer tokenizer, FeatureStats stats,
                     EvaluatorNet net)
    : config_(std::move(config)),
      tokenizer_(std::move(tokenizer)),
      stats_(stats),
      net_(std::move(net)) {}

Evaluator Evaluator::open(const std::filesystem::path& dir) {
  const std::string where = "evaluator bundle " + dir.string();
  try {
    const Bundle bundle = Bundle::open(dir);
    const json& m = bundle.manifest();
    if (!m.contains("kind") || m["kind"] != "evaluator")
      throw std::runtime_error(
          "manifest.json: kind: expected \"evaluator\", got " +
          (m.contains("kind") ? m["kind"].dump() : std::string("none (a model bundle?)")));
    const EvaluatorConfig config =
        parseEvaluatorConfig(bundle.config().dump(), "manifest.json: config");
    if (m.at("vocabulary").is_null())
      throw std::runtime_error("manifest.json: vocabulary: missing");
    Vocabulary vocabulary = Vocabulary::fromJson(m.at("vocabulary").dump());
    const FeatureStats stats = bundle.stats();
    EvaluatorNet net(config, vocabulary.size());
    bundle.loadInto("evaluator", *net);
    net->eval();
    for (torch::Tensor& p : net->parameters()) p.set_requires_grad(false);
    return Evaluator(config, Tokenizer(std::move(vocabulary), config.max_words), stats, net);
  } catch (const std::exception& e) {
    // Bundle's own messages already name the folder or file; the rest get the folder here.
    const std::string what = e.what();
    throw std::runtime_error(what.find(dir.string()) != std::string::npos ? "evaluator: " + what
                                                                          : where + ": " + what);
  }
}

torch::Tensor Evaluator::motionRows(const MotionClip& clip) const {
  MotionFeatures f = encodeFeatures(clip);
  stats_.normalize(f);
  torch::Tensor t =
      torch::from_blob(f.values.data(), {f.rows, kFeatureDim}, torch::kFloat32).clone();
  if (f.rows > config_.max_rows) {
    const int64_t start = (f.rows - config_.max_rows) / 2;
    t = t.slice(0, start, start + config_.max_rows);
  }
  return t;
}

torch::Tensor Evaluator::embedMotions(const std::vector<MotionClip>& clips) const {
  torch::NoGradGuard no_grad;
  EvaluatorNet net = net_;  // a holder sharing the weights; forward is not const
  net->eval();
  std::vector<torch::Tensor> out;
  for (size_t begin = 0; begin < clips.size(); begin += kEmbedBatch) {
    const size_t end = std::min(clips.size(), begin + kEmbedBatch);
    std::vector<torch::Tensor> rows;
    for (size_t i = begin; i < end; ++i) {
      if (clips[i].frames < 2 ||
          clips[i].xyz.size() != static_cast<size_t>(clips[i].frames) * kNumJoints * 3)
        throw std::invalid_argument("evaluator: motion " + std::to_string(i) +
                                    ": expected at least 2 frames of 25 joints, got " +
                                    std::to_string(clips[i].frames) + " frames");
      rows.push_back(motionRows(clips[i]));
    }
    const MotionTensorBatch b = collateMotions(rows);
    out.push_back(net->embedMotion(b.x, b.lengths));
  }
  if (out.empty()) return torch::zeros({0, config_.dim});
  return torch::cat(out, 0);
}

torch::Tensor Evaluator::embedTexts(const std::vector<std::string>& captions) const {
  torch::NoGradGuard no_grad;
  EvaluatorNet net = net_;  // a holder sharing the weights; forward is not const
  net->eval();
  std::vector<torch::Tensor> out;
  for (size_t begin = 0; begin < captions.size(); begin += kEmbedBatch) {
    const size_t end = std::min(captions.size(), begin + kEmbedBatch);
    std::vector<std::vector<int64_t>> ids;
    for (size_t i = begin; i < end; ++i) {
      try {
        ids.push_back(tokenizer_.encode(captions[i]));
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("evaluator: caption " + std::to_string(i) + ": " + e.what());
      }
    }
    const WordBatch b = collateWords(ids);
    out.push_back(net->embedText(b.ids, b.lengths));
  }
  if (out.empty()) return torch::zeros({0, config_.dim});
  return torch::cat(out, 0);
}

}  // namespace xmogen
