// Length estimator (models/length_estimator.h) on the stage-1 test zoo. What the zoo's lengths
// depend on: a clip is the chain of its planned actions, each with its own duration (a sit-down
// takes ~3 s, "jumps three times" scales with the count, walking arcs 3-8 s), and the captions
// name those actions in order ("walks forward, then sits down"). So a clip's length is a real
// function of its caption plus per-action noise (1 action: median 71 frames, 2: 149, 3: 198 in
// this zoo's train split): held-out captions must be predicted better than by the train median.
#include "models/length_estimator.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>

#include <catch2/catch.hpp>

#include "ae_test_zoo.h"
#include "core/median.h"
#include "models/model_config.h"
#include "models/motion_data.h"
#include "models/trainer.h"
#include "models/vocabulary.h"

using namespace xmogen;

namespace {

std::vector<std::string> captionsOf(const Dataset& d, const std::string& split) {
  std::vector<std::string> out;
  for (const std::string& id : d.split(split))
    for (const Caption& c : d.readCaptions(id)) out.push_back(c.text);
  return out;
}

// A tiny frozen text tower over the train captions' vocabulary (random weights: the estimator
// must work from whatever s the frozen tower gives; pre-training is another stage's test).
TransformerTextTower tinyTower(const Dataset& d) {
  const TextEncoderConfig config = builtinModelConfig("tiny").text;
  torch::manual_seed(3);
  const Tokenizer tok(Vocabulary::build(captionsOf(d, "train"), 1), config.max_words);
  TextEncoder encoder(config, tok.vocabulary().size());
  freezeModule(*encoder);
  return TransformerTextTower(tok, encoder);
}

double meanOf(const std::vector<double>& v, size_t begin, size_t end) {
  return std::accumulate(v.begin() + begin, v.begin() + end, 0.0) / (end - begin);
}

}  // namespace

TEST_CASE("length estimator: held-out captions beat the train median length", "[length]") {
  const Dataset& zoo = test::aeTestZoo();
  const TransformerTextTower tower = tinyTower(zoo);
  const LengthRange range = lengthRangeOf(zoo, "train");
  REQUIRE(range.min_tokens >= 1);
  REQUIRE(range.max_tokens > range.min_tokens);
  const LengthTrainingSet train = lengthTrainingSet(zoo, "train", tower);
  LengthTrainingSet held = lengthTrainingSet(zoo, "val", tower);
  const LengthTrainingSet test_split = lengthTrainingSet(zoo, "test", tower);
  held.sentence = torch::cat({held.sentence, test_split.sentence});
  held.frames = torch::cat({held.frames, test_split.frames});

  LengthEstimator est(tower.width(), range, LengthEstimatorOptions{});
  LengthTrainOptions options;
  options.steps = 400;
  const std::vector<double> losses = trainLengthEstimator(est, train, options);
  const double first = meanOf(losses, 0, 10),
               last = meanOf(losses, losses.size() - 20, losses.size());

  std::vector<double> train_frames;
  for (int64_t i = 0; i < train.frames.size(0); ++i)
    train_frames.push_back(static_cast<double>(train.frames[i].item<int64_t>()));
  const double train_median = median(train_frames);
  const std::vector<int> predicted = est->predictFrames(held.sentence);
  double mae = 0, mae_median = 0;
  const int64_t n = held.frames.size(0);
  for (int64_t i = 0; i < n; ++i) {
    const double truth = static_cast<double>(held.frames[i].item<int64_t>());
    mae += std::abs(predicted[i] - truth) / n;
    mae_median += std::abs(train_median - truth) / n;
  }
  WARN("length estimator: CE " << first << " -> " << last << "; held-out (" << n
                               << " captions) MAE " << mae << " frames vs train median ("
                               << train_median << ") " << mae_median << "; range "
                               << range.minFrames() << ".." << range.maxFrames() << " frames");
  CHECK(last < first);
  // Measured (seed-fixed, one thread): MAE 35.2 frames vs 40.3 for the train median; knowing each
  // clip's action count (an oracle the captions imply) gives 26.5. One-hot targets
  // (label_sd_tokens = 0) reach only 37.4: the mode over ~40 classes is noisy (header).
  CHECK(mae < 0.9 * mae_median);
  for (int f : predicted) {
    CHECK(f % kFramesPerToken == 0);
    CHECK(f >= range.minFrames());
    CHECK(f <= range.maxFrames());
  }
}

TEST_CASE("length estimator: seeded sampling, determinism, range round trip, bad input",
          "[length]") {
  const LengthRange range{10, 49};
  const auto s = torch::randn({6, 16}, makeGenerator(4));
  LengthEstimatorOptions o;
  o.seed = 5;
  LengthEstimator a(16, range, o), b(16, range, o);
  CHECK(a->predictFrames(s) == b->predictFrames(s));
  at::Generator g1 = makeGenerator(9), g2 = makeGenerator(9), g3 = makeGenerator(10);
  const auto x = a->predictFrames(s, g1, 2.0);
  CHECK(x == a->predictFrames(s, g2, 2.0));
  // Six draws from 40 near-uniform classes agree by chance with probability ~ 40^-6.
  CHECK(x != a->predictFrames(s, g3, 2.0));
  for (int f : x) CHECK((f >= 40 && f <= 196 && f % 4 == 0));
  CHECK(a->range().min_tokens == 10);
  CHECK(a->range().max_tokens == 49);
  // The range survives the buffers (what a bundle part stores) and the manifest JSON.
  const LengthRange back = lengthRangeFromJson(lengthRangeJson(range));
  CHECK(back.min_tokens == 10);
  CHECK(back.max_tokens == 49);
  CHECK_THROWS_WITH((lengthRangeFromJson(nlohmann::json{{"min_tokens", 5}})),
                    Catch::Contains("max_tokens"));
  CHECK_THROWS_WITH((LengthEstimator(16, LengthRange{5, 4})),
                    Catch::Contains("min_tokens <= max_tokens"));
  CHECK_THROWS_AS(a->predictFrames(s, g1, 0.0), std::invalid_argument);
  // Loss clamps lengths outside the range into its end classes.
  const auto logits = torch::zeros({2, range.classes()});
  LengthEstimatorOptions hard = o;
  hard.label_sd_tokens = 0;
  LengthEstimator h(16, range, hard);
  CHECK(h->loss(logits, torch::tensor({int64_t{4}, int64_t{1000}})).item<double>() ==
        Approx(std::log(static_cast<double>(range.classes()))));
  CHECK(tokensOfFrames(3) == 1);
  CHECK(tokensOfFrames(199) == 49);
}

TEST_CASE("length estimator: the step plugs into TrainLoop, the same seed, the same weights",
          "[length]") {
  // A synthetic text->length relation: the first feature's sign decides short (12 tokens) or
  // long (40 tokens) clips.
  const auto s = torch::randn({256, 16}, makeGenerator(2));
  LengthTrainingSet data;
  data.sentence = s;
  data.frames = torch::where(s.select(1, 0) > 0, torch::full({256}, int64_t{160}),
                             torch::full({256}, int64_t{48}));
  const auto train = [&](const std::string& dir) {
    std::filesystem::remove_all(dir);
    LengthEstimatorOptions o;
    o.seed = 3;
    // One-hot targets, so that the loss can halve (smoothed targets have an entropy floor).
    o.label_sd_tokens = 0;
    LengthEstimator est(16, LengthRange{10, 49}, o);
    TrainLoopOptions t;
    t.total_steps = 120;
    t.lr = {3e-3, 10, 120, 0.1};
    t.log_every = 1000;
    t.checkpoint_every = 0;
    t.run_dir = dir;
    TrainLoop loop(t);
    at::Generator gen = makeGenerator(11);
    loop.addModule("length", est.ptr());
    loop.addGenerator("length_data", gen);
    LengthEstimatorStep step(est, data, 32, gen);
    std::vector<double> losses;
    loop.run([&](int i) {
      auto l = step(i);
      losses.push_back(l.at("length_ce"));
      return l;
    });
    std::filesystem::remove_all(dir);
    return std::make_pair(est, losses);
  };
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("xmogen_length_loop_" + std::to_string(::getpid())))
                              .string();
  auto [a, la] = train(dir + "a");
  auto [b, lb] = train(dir + "b");
  CHECK(la == lb);
  CHECK(torch::equal(a->fc1_->weight, b->fc1_->weight));
  CHECK(meanOf(la, la.size() - 10, la.size()) < 0.5 * meanOf(la, 0, 10));
  const std::vector<int> f = a->predictFrames(s.slice(0, 0, 64));
  int right = 0;
  for (int i = 0; i < 64; ++i)
    right += std::abs(f[i] - data.frames[i].item<int64_t>()) <= 8;  // within 2 tokens
  CHECK(right >= 60);
}
