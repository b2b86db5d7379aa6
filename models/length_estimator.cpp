#include "models/length_estimator.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace xmogen {

namespace {

void checkRange(const LengthRange& r, const char* where) {
  if (r.min_tokens < 1 || r.max_tokens < r.min_tokens)
    throw std::invalid_argument(std::string(where) +
                                ": expected 1 <= min_tokens <= max_tokens, got " +
                                std::to_string(r.min_tokens) + ".." + std::to_string(r.max_tokens));
}

// Inverted dropout with the caller's generator (torch::nn::Dropout draws from the global one).
torch::Tensor dropoutWith(const torch::Tensor& x, double p, at::Generator& gen) {
  if (p <= 0) return x;
  const auto keep = torch::empty_like(x).bernoulli_(1.0 - p, gen);
  return x * keep / (1.0 - p);
}

}  // namespace

int tokensOfFrames(int frames) { return std::max(1, frames / kFramesPerToken); }

LengthRange lengthRangeOf(const Dataset& dataset, const std::string& split) {
  const std::vector<std::string>& ids = dataset.split(split);
  if (ids.empty())
    throw std::runtime_error("lengthRangeOf: split '" + split + "' of " + dataset.dir().string() +
                             " has no clips");
  LengthRange r{std::numeric_limits<int>::max(), 0};
  std::map<std::string, int> frames;
  for (const ClipMeta& c : dataset.clips()) frames[c.id] = c.frames;
  for (const std::string& id : ids) {
    const int t = tokensOfFrames(frames.at(id));
    r.min_tokens = std::min(r.min_tokens, t);
    r.max_tokens = std::max(r.max_tokens, t);
  }
  return r;
}

nlohmann::json lengthRangeJson(const LengthRange& range) {
  return {{"min_tokens", range.min_tokens},
          {"max_tokens", range.max_tokens},
          {"frames_per_token", kFramesPerToken}};
}

LengthRange lengthRangeFromJson(const nlohmann::json& json) {
  for (const char* key : {"min_tokens", "max_tokens"})
    if (!json.is_object() || !json.contains(key) || !json[key].is_number_integer())
      throw std::invalid_argument(std::string("length range: expected an integer '") + key + "'");
  if (json.contains("frames_per_token") && json["frames_per_token"] != kFramesPerToken)
    throw std::invalid_argument("length range: expected frames_per_token " +
                                std::to_string(kFramesPerToken));
  LengthRange r{json["min_tokens"].get<int>(), json["max_tokens"].get<int>()};
  checkRange(r, "length range");
  return r;
}

LengthEstimatorImpl::LengthEstimatorImpl(int64_t text_width, const LengthRange& range,
                                         const LengthEstimatorOptions& options)
    : dropout_(options.dropout), label_sd_(options.label_sd_tokens) {
  checkRange(range, "LengthEstimator");
  if (text_width < 1 || options.hidden < 1)
    throw std::invalid_argument("LengthEstimator: expected text width and hidden >= 1");
  if (!(options.dropout >= 0 && options.dropout < 1))
    throw std::invalid_argument("LengthEstimator: expected dropout in [0, 1)");
  if (!(options.label_sd_tokens >= 0))
    throw std::invalid_argument("LengthEstimator: expected label_sd_tokens >= 0");
  fc1_ = register_module("fc1", torch::nn::Linear(text_width, options.hidden));
  fc2_ = register_module("fc2", torch::nn::Linear(options.hidden, options.hidden));
  out_ = register_module("out", torch::nn::Linear(options.hidden, range.classes()));
  token_range_ = register_buffer(
      "token_range", torch::tensor({int64_t{range.min_tokens}, int64_t{range.max_tokens}}));
  // PyTorch's default initialisation, from a private generator: the model depends on its seed.
  at::Generator gen = at::detail::createCPUGenerator(options.seed);
  torch::NoGradGuard no_grad;
  for (torch::nn::Linear* l : {&fc1_, &fc2_, &out_}) {
    const double bound = 1.0 / std::sqrt(static_cast<double>((*l)->weight.size(1)));
    (*l)->weight.uniform_(-bound, bound, gen);
    (*l)->bias.uniform_(-bound, bound, gen);
  }
}

LengthRange LengthEstimatorImpl::range() const {
  return {static_cast<int>(token_range_[0].item<int64_t>()),
          static_cast<int>(token_range_[1].item<int64_t>())};
}

torch::Tensor LengthEstimatorImpl::forward(const torch::Tensor& sentence,
                                           c10::optional<at::Generator> generator) {
  TORCH_CHECK(sentence.dim() == 2 && sentence.size(1) == fc1_->weight.size(1),
              "LengthEstimator: expected s (B, ", fc1_->weight.size(1), "), got ",
              sentence.sizes());
  const bool drop = is_training() && generator.has_value();
  auto h = torch::gelu(fc1_(sentence));
  if (drop) h = dropoutWith(h, dropout_, *generator);
  h = torch::gelu(fc2_(h));
  if (drop) h = dropoutWith(h, dropout_, *generator);
  return out_(h);
}

torch::Tensor LengthEstimatorImpl::loss(const torch::Tensor& logits,
                                        const torch::Tensor& frames) const {
  const LengthRange r = range();
  const auto tokens = torch::clamp(torch::div(frames.to(torch::kInt64), kFramesPerToken, "floor"),
                                   r.min_tokens, r.max_tokens);
  if (label_sd_ <= 0) return torch::nn::functional::cross_entropy(logits, tokens - r.min_tokens);
  const auto classes = torch::arange(r.min_tokens, r.max_tokens + 1, torch::kFloat32);
  const auto d = (classes.unsqueeze(0) - tokens.to(torch::kFloat32).unsqueeze(1)) / label_sd_;
  const auto target = torch::softmax(-0.5 * d * d, 1);
  return -(target * torch::log_softmax(logits, 1)).sum(1).mean();
}

std::vector<int> LengthEstimatorImpl::predictFrames(const torch::Tensor& sentence,
                                                    c10::optional<at::Generator> generator,
                                                    double temperature) {
  if (!(temperature > 0))
    throw std::invalid_argument("LengthEstimator: expected a sampling temperature > 0");
  torch::NoGradGuard no_grad;
  const bool was_training = is_training();
  eval();
  const auto logits = forward(sentence.to(torch::kFloat32));
  if (was_training) train();
  const auto cls = generator ? torch::multinomial(torch::softmax(logits / temperature, 1), 1,
                                                  /*replacement=*/true, *generator)
                                   .squeeze(1)
                             : logits.argmax(1);
  const int min_tokens = range().min_tokens;
  std::vector<int> out;
  const auto c = cls.to(torch::kInt64).contiguous();
  for (int64_t i = 0; i < c.size(0); ++i)
    out.push_back(static_cast<int>((min_tokens + c[i].item<int64_t>()) * kFramesPerToken));
  return out;
}

LengthTrainingSet lengthTrainingSet(const Dataset& dataset, const std::string& split,
                                    const TextTower& tower, int encode_batch) {
  std::map<std::string, int> frames;
  for (const ClipMeta& c : dataset.clips()) frames[c.id] = c.frames;
  LengthTrainingSet set;
  std::vector<int64_t> lengths;
  for (const std::string& id : dataset.split(split))
    for (const Caption& c : dataset.readCaptions(id)) {
      set.captions.push_back(c.text);
      // A caption of a time span asks for that span's length, not the whole clip's.
      const int whole = frames.at(id);
      lengths.push_back(
          c.end_s > c.start_s
              ? std::clamp(static_cast<int>(std::lround((c.end_s - c.start_s) * kFps)), 1, whole)
              : whole);
    }
  if (set.captions.empty())
    throw std::runtime_error("lengthTrainingSet: split '" + split + "' of " +
                             dataset.dir().string() +
                             " has no captioned clips: the generator and the length estimator "
                             "learn from captions (texts/ID.txt); import with --captions FILE, or "
                             "train only ae and mcm on it");
  std::vector<torch::Tensor> rows;
  for (size_t i = 0; i < set.captions.size(); i += encode_batch) {
    const size_t end = std::min(set.captions.size(), i + encode_batch);
    rows.push_back(
        tower.encode(std::vector<std::string>(set.captions.begin() + i, set.captions.begin() + end))
            .sentence);
  }
  set.sentence = torch::cat(rows).to(torch::kFloat32).contiguous();
  set.frames = torch::tensor(lengths, torch::kInt64);
  return set;
}

LengthEstimatorStep::LengthEstimatorStep(LengthEstimator estimator, const LengthTrainingSet& data,
                                         int batch, at::Generator generator)
    : estimator_(std::move(estimator)),
      data_(data),
      batch_(batch),
      generator_(std::move(generator)) {
  if (batch < 1) throw std::invalid_argument("LengthEstimatorStep: expected batch >= 1");
  if (!data.sentence.defined() || data.sentence.size(0) == 0)
    throw std::invalid_argument("LengthEstimatorStep: expected a non-empty training set");
}

std::map<std::string, double> LengthEstimatorStep::operator()(int /*step*/) {
  estimator_->train();
  const auto rows = torch::randint(data_.sentence.size(0), {batch_}, generator_, torch::kInt64);
  const auto logits = estimator_->forward(data_.sentence.index_select(0, rows), generator_);
  const auto loss = estimator_->loss(logits, data_.frames.index_select(0, rows));
  loss.backward();
  return {{"length_ce", loss.item<double>()}};
}

std::vector<double> trainLengthEstimator(LengthEstimator& estimator, const LengthTrainingSet& data,
                                         const LengthTrainOptions& options) {
  if (options.steps < 1) throw std::invalid_argument("trainLengthEstimator: expected steps >= 1");
  at::Generator gen = at::detail::createCPUGenerator(options.seed);
  LengthEstimatorStep step(estimator, data, options.batch, gen);
  torch::optim::AdamW optimizer(
      estimator->parameters(),
      torch::optim::AdamWOptions(options.lr).weight_decay(options.weight_decay));
  std::vector<double> losses;
  for (int s = 0; s < options.steps; ++s) {
    optimizer.zero_grad();
    losses.push_back(step(s).at("length_ce"));
    optimizer.step();
  }
  estimator->eval();
  return losses;
}

}  // namespace xmogen
