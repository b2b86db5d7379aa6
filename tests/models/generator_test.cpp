#include "models/generator.h"

#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include "core/dataset_writer.h"
#include "core/zoo.h"
#include "models/ae_test_helpers.h"
#include "models/ae_test_zoo.h"
#include "models/gen_training.h"
#include "models/length_estimator.h"
#include "models/text_encoder.h"
#include "models/tokenizer.h"
#include "tests/test_paths.h"

using namespace xmogen;

namespace {

constexpr int64_t kTextWidth = 24;  // not config.text.width: the tower may be another one

// Random text features of B captions with the given word counts (padding after them).
TextFeatures randomText(const std::vector<int64_t>& words, int64_t max_words) {
  const int64_t batch = static_cast<int64_t>(words.size());
  TextFeatures t;
  t.sentence = torch::randn({batch, kTextWidth});
  t.words = torch::randn({batch, max_words, kTextWidth});
  t.padding = torch::zeros({batch, max_words}, torch::kBool);
  for (int64_t i = 0; i < batch; ++i) t.padding[i].slice(0, words[i]).fill_(true);
  t.words.masked_fill_(t.padding.unsqueeze(-1), 0.0);
  return t;
}

torch::Tensor randomTpose(int64_t batch) {
  std::vector<BodyPlan> plans;
  for (int64_t i = 0; i < batch; ++i)
    plans.push_back(i % 2 ? BodyPlan::kQuadruped : BodyPlan::kBiped);
  return tposeTensor(0.2 + 0.3 * torch::rand({batch, kNumBones}), plans);
}

XMoGenGenerator tinyGenerator(bool use_words = true, bool use_tpose = true) {
  ModelConfig c = test::tinyConfig();
  c.mtrans.use_words = use_words;
  c.mtrans.use_tpose = use_tpose;
  XMoGenGenerator g(c, kTextWidth);
  g->eval();
  return g;
}

torch::Tensor noMask(int64_t b, int64_t l) { return torch::zeros({b, l}, torch::kBool); }

}  // namespace

TEST_CASE("generator: hidden and velocity shapes, ablations, refusals", "[generator]") {
  torch::manual_seed(0);
  const ModelConfig c = test::tinyConfig();
  for (const auto& [words, tpose] :
       std::vector<std::pair<bool, bool>>{{true, true}, {false, true}, {true, false}}) {
    INFO("use_words " << words << " use_tpose " << tpose);
    XMoGenGenerator g = tinyGenerator(words, tpose);
    CHECK(g->latentDim() == c.ae.latent);
    CHECK(g->width() == c.mtrans.width);
    const TextMemory memory = g->encodeText(randomText({3, 5, 1}, 6));
    CHECK(memory.batch() == 3);
    CHECK(memory.keys.size() == static_cast<size_t>(c.mtrans.layers));
    CHECK(memory.padding.size(1) == (words ? 7 : 1));
    const torch::Tensor tokens = torch::randn({3, 8, c.ae.latent});
    const torch::Tensor masked = torch::rand({3, 8}) < 0.5;
    const torch::Tensor h = g->hidden(tokens, masked, randomTpose(3), memory);
    CHECK(h.sizes() == torch::IntArrayRef({3, 8, c.mtrans.width}));
    CHECK(torch::isfinite(h).all().item<bool>());
    const torch::Tensor v = g->velocity(torch::randn({24, c.ae.latent}), torch::rand({24}),
                                        h.reshape({24, c.mtrans.width}));
    CHECK(v.sizes() == torch::IntArrayRef({24, c.ae.latent}));
    CHECK(g->nullText(4).batch() == 4);
  }
  XMoGenGenerator g = tinyGenerator();
  const TextMemory memory = g->encodeText(randomText({3, 5}, 5));
  const torch::Tensor tokens = torch::randn({2, 8, c.ae.latent});
  CHECK_THROWS_WITH(g->hidden(torch::randn({2, 8, 5}), noMask(2, 8), randomTpose(2), memory),
                    Catch::Contains("tokens of shape (B, L, 16)"));
  CHECK_THROWS_WITH(g->hidden(tokens, noMask(2, 7), randomTpose(2), memory),
                    Catch::Contains("mask of shape (2, 8)"));
  CHECK_THROWS_WITH(g->hidden(tokens, noMask(2, 8), torch::zeros({2, 24, 3}), memory),
                    Catch::Contains("T-pose"));
  CHECK_THROWS_WITH(g->hidden(tokens, noMask(2, 8), randomTpose(2), g->nullText(3)),
                    Catch::Contains("text memory of 2 rows"));
  CHECK_THROWS_WITH(g->velocity(torch::randn({4, 16}), torch::rand({3}), torch::randn({4, 64})),
                    Catch::Contains("tau of shape (4)"));
  TextFeatures wide = randomText({2}, 3);
  wide.sentence = torch::randn({1, 32});
  CHECK_THROWS_WITH(g->encodeText(wide), Catch::Contains("(B, 24)"));
  // Latent statistics round-trip and refuse a zero spread.
  const torch::Tensor mean = torch::randn({c.ae.latent}), std = torch::rand({c.ae.latent}) + 0.5;
  g->setLatentStatistics(mean, std);
  CHECK(torch::allclose(g->denormalizeLatents(g->normalizeLatents(tokens)), tokens, 1e-5, 1e-5));
  CHECK(torch::allclose(g->normalizeLatents(mean.expand({3, c.ae.latent})),
                        torch::zeros({3, c.ae.latent}), 1e-6, 1e-6));
  CHECK_THROWS(g->setLatentStatistics(mean, torch::zeros({c.ae.latent})));
}

TEST_CASE("generator: padded motion and word positions never change the other positions",
          "[generator]") {
  torch::manual_seed(1);
  XMoGenGenerator g = tinyGenerator();
  torch::NoGradGuard no_grad;
  const int64_t d = g->latentDim();
  const torch::Tensor tokens = torch::randn({2, 8, d});
  const torch::Tensor masked = torch::rand({2, 8}) < 0.4;
  const torch::Tensor tpose = randomTpose(2);
  TextFeatures text = randomText({2, 4}, 5);
  const TextMemory memory = g->encodeText(text);
  torch::Tensor valid = torch::ones({2, 8}, torch::kBool);
  valid[0].slice(0, 5).fill_(false);  // row 0 is 5 tokens long

  const torch::Tensor h = g->hidden(tokens, masked, tpose, memory, valid);
  torch::Tensor changed = tokens.clone();
  changed[0].slice(0, 5).normal_();
  const torch::Tensor h2 = g->hidden(changed, masked, tpose, memory, valid);
  CHECK(torch::equal(h[0].slice(0, 0, 5), h2[0].slice(0, 0, 5)));
  CHECK(torch::equal(h[1], h2[1]));

  // A padded batch row gives what the row gives alone, at its own length.
  const torch::Tensor alone =
      g->hidden(tokens[0].slice(0, 0, 5).unsqueeze(0), masked[0].slice(0, 0, 5).unsqueeze(0),
                tpose[0].unsqueeze(0), memory.select(torch::tensor({0}, torch::kInt64)));
  CHECK(torch::allclose(alone[0], h[0].slice(0, 0, 5), 1e-5, 1e-5));

  // Word features at padded positions are never read.
  TextFeatures noisy = text;
  noisy.words = text.words.clone();
  noisy.words[0].slice(0, 2).normal_();
  const torch::Tensor h3 = g->hidden(tokens, masked, tpose, g->encodeText(noisy), valid);
  CHECK(torch::equal(h, h3));
}

TEST_CASE("generator: TextMemory concat and select equal separate passes", "[generator]") {
  torch::manual_seed(2);
  XMoGenGenerator g = tinyGenerator();
  torch::NoGradGuard no_grad;
  const int64_t d = g->latentDim();
  const TextMemory a = g->encodeText(randomText({3, 1}, 3));
  const TextMemory b = g->encodeText(randomText({6, 2, 4}, 6));
  const TextMemory both = TextMemory::concat(a, b);
  REQUIRE(both.batch() == 5);
  CHECK(both.padding.size(1) == 7);
  const torch::Tensor tokens = torch::randn({5, 6, d});
  const torch::Tensor masked = torch::rand({5, 6}) < 0.5;
  const torch::Tensor tpose = randomTpose(5);
  const torch::Tensor h = g->hidden(tokens, masked, tpose, both);
  const torch::Tensor ha =
      g->hidden(tokens.slice(0, 0, 2), masked.slice(0, 0, 2), tpose.slice(0, 0, 2), a);
  const torch::Tensor hb = g->hidden(tokens.slice(0, 2), masked.slice(0, 2), tpose.slice(0, 2), b);
  CHECK(torch::allclose(h, torch::cat({ha, hb}), 1e-5, 1e-5));
  // Conditional and unconditional halves of a guidance batch.
  const TextMemory cfg = TextMemory::concat(a, g->nullText(2));
  const torch::Tensor hn =
      g->hidden(tokens.slice(0, 0, 2), masked.slice(0, 0, 2), tpose.slice(0, 0, 2), g->nullText(2));
  const torch::Tensor hc =
      g->hidden(tokens.slice(0, 0, 2).repeat({2, 1, 1}), masked.slice(0, 0, 2).repeat({2, 1}),
                tpose.slice(0, 0, 2).repeat({2, 1, 1}), cfg);
  CHECK(torch::allclose(hc, torch::cat({ha, hn}), 1e-5, 1e-5));

  const torch::Tensor index = torch::tensor({4, 0, 2}, torch::kInt64);
  const torch::Tensor hs = g->hidden(tokens.index_select(0, index), masked.index_select(0, index),
                                     tpose.index_select(0, index), both.select(index));
  CHECK(torch::allclose(hs, h.index_select(0, index), 1e-5, 1e-5));
}

TEST_CASE("generator: dropped and fully padded text rows give finite, null-condition output",
          "[generator]") {
  torch::manual_seed(3);
  XMoGenGenerator g = tinyGenerator();
  torch::NoGradGuard no_grad;
  const int64_t d = g->latentDim();
  const TextFeatures text = randomText({4, 0, 2}, 4);  // row 1: every word padded
  const torch::Tensor drop = torch::tensor({false, false, true});
  const TextMemory memory = g->encodeText(text, drop);
  const torch::Tensor tokens = torch::randn({3, 5, d});
  const torch::Tensor masked = torch::rand({3, 5}) < 0.5;
  const torch::Tensor tpose = randomTpose(3);
  const torch::Tensor h = g->hidden(tokens, masked, tpose, memory);
  CHECK(torch::isfinite(h).all().item<bool>());
  // A dropped row is the null condition.
  const torch::Tensor hn =
      g->hidden(tokens.slice(0, 2), masked.slice(0, 2), tpose.slice(0, 2), g->nullText(1));
  CHECK(torch::allclose(h.slice(0, 2), hn, 1e-5, 1e-5));
  // A memory with no attended position at all (not one encodeText makes, but one a caller
  // could build) gives zero cross-attention, not NaN.
  TextMemory empty = memory;
  empty.padding = torch::ones_like(memory.padding);
  CHECK(torch::isfinite(g->hidden(tokens, masked, tpose, empty)).all().item<bool>());
  // So does a motion row with no valid position without the T-pose token.
  XMoGenGenerator no_tpose = tinyGenerator(true, false);
  const torch::Tensor valid = torch::tensor({{true, true, true, false, false},
                                             {false, false, false, false, false},
                                             {true, true, true, true, true}});
  CHECK(torch::isfinite(no_tpose->hidden(tokens, masked, {}, no_tpose->encodeText(text), valid))
            .all()
            .item<bool>());
}

// ---- training -----------------------------------------------------------------------------

namespace {

// Frozen stage-1 parts and a text tower on the small zoo, trained once per test process (short
// runs: the generator tests need latents with structure, not good stage-1 models).
struct GenFixture {
  ModelConfig config = test::tinyConfig();
  std::unique_ptr<MotionData> train;
  std::unique_ptr<TransformerTextTower> tower;
  MotionAe ae{nullptr};
  Mcm mcm{nullptr};
  std::vector<BodyPlan> plans;
};

const GenFixture& genFixture() {
  static const GenFixture fixture = [] {
    GenFixture f;
    const Dataset& zoo = test::aeTestZoo();
    const FeatureStats stats = zoo.readStats();
    f.train = std::make_unique<MotionData>(MotionData::load(zoo, "train", stats));
    // An untrained, frozen text encoder: its features already tell captions apart, which is
    // all these tests need. (text_pretrain.h cannot be included next to motion_ae.h: both
    // define xmogen::MotionEncoder.)
    std::vector<std::string> captions;
    for (size_t i = 0; i < f.train->size(); ++i)
      for (const Caption& c : f.train->item(i).captions) captions.push_back(c.text);
    Vocabulary vocabulary = Vocabulary::build(captions, 1);
    torch::manual_seed(5);
    TextEncoder encoder(f.config.text, vocabulary.size());
    freezeModule(*encoder);
    f.tower = std::make_unique<TransformerTextTower>(
        Tokenizer(std::move(vocabulary), f.config.text.max_words), encoder);
    f.ae = MotionAe(f.config.ae, stats);
    trainMotionAe(f.ae, *f.train, f.config.train, 60, 5);
    f.mcm = makeMcm(f.config.mcm, f.ae, *f.train);
    trainMcm(f.mcm, f.ae, *f.train, f.config.train, 60, 5);
    freezeModule(*f.ae);
    freezeModule(*f.mcm);
    f.plans = speciesPlans(*f.train, zoo.species());
    return f;
  }();
  return fixture;
}

TrainHistory trainTiny(const ModelConfig& config, int steps, uint64_t seed) {
  const GenFixture& f = genFixture();
  torch::manual_seed(seed);
  XMoGenGenerator g(config, f.tower->width());
  MotionAe ae = f.ae;
  Mcm mcm = f.mcm;
  return trainGenerator(g, ae, mcm, *f.tower, *f.train, f.plans, config, steps, seed);
}

}  // namespace

TEST_CASE("generator training: the loss falls by half and the same seed repeats the history",
          "[generator][training]") {
  const GenFixture& f = genFixture();
  const TrainHistory h = trainTiny(f.config, f.config.train.gen_steps, 11);
  const double head = test::headMean(h.loss, 10), tail = test::tailMean(h.loss, 10);
  INFO("generator loss " << head << " -> " << tail << " over " << h.loss.size() << " steps, "
                         << h.seconds_per_step << " s/step");
  CHECK(tail < 0.5 * head);
  const TrainHistory again = trainTiny(f.config, 12, 11), other = trainTiny(f.config, 12, 11);
  CHECK(again.loss == other.loss);
  CHECK(trainTiny(f.config, 12, 12).loss != again.loss);
}

TEST_CASE("generator training: the ablations (no word features, no T-pose token) train",
          "[generator][training]") {
  ModelConfig c = genFixture().config;
  c.mtrans.use_words = false;
  TrainHistory h = trainTiny(c, 3, 1);
  CHECK(std::isfinite(h.loss.back()));
  c.mtrans.use_words = true;
  c.mtrans.use_tpose = false;
  h = trainTiny(c, 3, 1);
  CHECK(std::isfinite(h.loss.back()));
}

TEST_CASE("generator training: a caption of a time span trains on its span's tokens",
          "[generator][training]") {
  // captionTokens: 20 fps, 4 feature rows a token; a whole-clip caption (0#0) is every token.
  CHECK(captionTokens({"walks", 0, 0}, 30) == std::pair<int, int>{0, 30});
  CHECK(captionTokens({"turns", 1.0, 3.0}, 30) == std::pair<int, int>{5, 15});
  CHECK(captionTokens({"late", 9.0, 99.0}, 30) == std::pair<int, int>{29, 30});  // at least one
  CHECK(captionTokens({"odd", 2.0, 1.0}, 30) == std::pair<int, int>{0, 30});     // no span: whole

  // A clip whose only caption is of 1.0 - 2.0 s: every row is a window of tokens 5 .. 10.
  const GenFixture& f = genFixture();
  const Species& tiger = builtinSpecies().at("tiger");
  const std::filesystem::path dir = test::freshTempPath("gen_span_captions");
  {
    DatasetWriter w(dir, true);
    const MotionClip clip = makeZooClip(tiger, 5, 0).motion;
    REQUIRE(clip.frames > 60);
    w.addClip("t", clip, {{"the tiger turns", 1.0, 2.0}},
              "{\"id\":\"t\",\"species\":\"tiger\",\"source\":\"test\",\"frames\":" +
                  std::to_string(clip.frames) + ",\"fps\":20}",
              kTrainSplit);
    w.commit(SpeciesTable({tiger}));
  }
  const Dataset d = Dataset::open(dir);
  const MotionData data = MotionData::load(d, "train", test::aeTestZoo().readStats());
  MotionAe ae = f.ae;
  const std::vector<torch::Tensor> latents = clipLatents(ae, data);
  torch::manual_seed(6);
  XMoGenGenerator g(f.config, f.tower->width());
  g->setLatentStatistics(torch::zeros({f.config.ae.latent}), torch::ones({f.config.ae.latent}));
  torch::Generator rng = makeGenerator(4);
  for (const int cap : {64, 3}) {
    INFO("cap " << cap);
    const ClipBatch b = sampleClipBatch(latents, data, g, 8, cap, rng);
    for (int k = 0; k < b.size(); ++k) {
      CHECK(b.captions[k] == 0);
      CHECK(b.starts[k] >= 5);
      CHECK(b.starts[k] + b.lengths[k] <= 10);
      CHECK(b.lengths[k] == std::min(5, cap));
    }
  }
  // The length estimator learns the span's length (1 s: 20 frames), not the clip's.
  const LengthTrainingSet lengths = lengthTrainingSet(d, "train", *f.tower);
  REQUIRE(lengths.frames.size(0) == 1);
  CHECK(lengths.frames[0].item<int64_t>() == 20);
  std::filesystem::remove_all(dir);
}

TEST_CASE("generator training: batches are whole clips, capped ones a window of their latents",
          "[generator][training]") {
  const GenFixture& f = genFixture();
  MotionAe ae = f.ae;
  const std::vector<torch::Tensor> latents = clipLatents(ae, *f.train);
  REQUIRE(latents.size() == f.train->size());
  int longest_clip = 0;
  for (size_t i = 0; i < latents.size(); ++i) {
    CHECK(latents[i].size(0) == f.train->item(i).rows() / 4);
    longest_clip = std::max(longest_clip, static_cast<int>(latents[i].size(0)));
  }
  // Each clip on its own: the same tokens as encoding it alone (no neighbour in a batch).
  {
    torch::NoGradGuard no_grad;
    CHECK(torch::allclose(latents[3], ae->encode(f.train->wholeClip(3).features)[0]));
  }
  torch::manual_seed(6);
  XMoGenGenerator g(f.config, f.tower->width());
  const auto [mean, std] = latentStatistics(latents);
  g->setLatentStatistics(mean, std);
  for (const int cap : {longest_clip, 12}) {
    INFO("cap " << cap << " tokens");
    torch::Generator rng = makeGenerator(3);
    const ClipBatch b = sampleClipBatch(latents, *f.train, g, 16, cap, rng);
    REQUIRE(b.size() == 16);
    int longest = 0;
    bool some_capped = false;
    for (int k = 0; k < b.size(); ++k) {
      const int tokens = static_cast<int>(latents[b.clips[k]].size(0));
      CHECK(b.lengths[k] == std::min(tokens, cap));
      some_capped = some_capped || tokens > cap;
      if (tokens <= cap) CHECK(b.starts[k] == 0);
      CHECK(b.starts[k] + b.lengths[k] <= tokens);
      CHECK(torch::allclose(
          b.latents[k].narrow(0, 0, b.lengths[k]),
          g->normalizeLatents(latents[b.clips[k]].narrow(0, b.starts[k], b.lengths[k]))));
      CHECK(b.valid[k].sum().item<int64_t>() == b.lengths[k]);
      CHECK(b.valid[k].narrow(0, 0, b.lengths[k]).all().item<bool>());
      CHECK(torch::equal(b.bones[k], f.train->item(b.clips[k]).bones));
      longest = std::max(longest, b.lengths[k]);
    }
    CHECK(b.latents.size(1) == longest);
    CHECK(some_capped == (cap < longest_clip));
    // The same generator state draws the same batch.
    torch::Generator again = makeGenerator(3);
    CHECK(sampleClipBatch(latents, *f.train, g, 16, cap, again).clips == b.clips);
  }
}

TEST_CASE("generator loss: padding of a batch of whole clips is never read",
          "[generator][training]") {
  const GenFixture& f = genFixture();
  ModelConfig c = f.config;
  c.flow.guide_weight = 0.5;
  MotionAe ae = f.ae;
  Mcm mcm = f.mcm;
  const std::vector<torch::Tensor> latents = clipLatents(ae, *f.train);
  torch::manual_seed(7);
  XMoGenGenerator g(c, f.tower->width());
  const auto [mean, std] = latentStatistics(latents);
  g->setLatentStatistics(mean, std);
  trainGenerator(g, ae, mcm, *f.tower, *f.train, f.plans, c, 5, 7);  // open the head's gates
  torch::Generator rng = makeGenerator(8);
  const ClipBatch b = sampleClipBatch(latents, *f.train, g, 12, 1000, rng);
  REQUIRE(b.valid.logical_not().any().item<bool>());  // rows of several lengths
  std::vector<BodyPlan> plans;
  std::vector<std::string> captions;
  for (int k = 0; k < b.size(); ++k) {
    plans.push_back(f.plans.at(f.train->item(b.clips[k]).species_index));
    captions.push_back(f.train->item(b.clips[k]).captions.at(std::max(0, b.captions[k])).text);
  }
  const torch::Tensor tpose = tposeTensor(b.bones, plans);
  const TextFeatures text = f.tower->encode(captions);
  g->eval();  // dropout off (the tiny config has none, but the test must not depend on it)
  torch::Generator r1 = makeGenerator(9), r2 = makeGenerator(9);
  const GeneratorLoss clean =
      generatorLoss(g, mcm, b.latents, tpose, text, b.bones, c, r1, {}, b.valid);
  const torch::Tensor garbage =
      torch::where(b.valid.unsqueeze(-1), b.latents, 100 * torch::randn_like(b.latents));
  const GeneratorLoss noisy =
      generatorLoss(g, mcm, garbage, tpose, text, b.bones, c, r2, {}, b.valid);
  CHECK(clean.flow.item<double>() == noisy.flow.item<double>());
  CHECK(clean.guide.item<double>() == noisy.guide.item<double>());
  CHECK(clean.guide.item<double>() > 0);
  // A mask that is not a prefix, or an empty row, is refused.
  torch::Tensor holes = b.valid.clone();
  holes[0][0] = false;
  CHECK_THROWS_WITH(generatorLoss(g, mcm, b.latents, tpose, text, b.bones, c, r1, {}, holes),
                    Catch::Contains("first L_b >= 1 positions"));
}

TEST_CASE("generator loss: the MCM guidance alone sends gradient into the generator",
          "[generator][training]") {
  const GenFixture& f = genFixture();
  ModelConfig c = f.config;
  c.flow.guide_weight = 0.5;
  torch::manual_seed(4);
  XMoGenGenerator g(c, f.tower->width());
  MotionAe ae = f.ae;
  Mcm mcm = f.mcm;
  // A few steps first: the head's zero-initialised gates and output layer (DiT) pass no
  // gradient to anything below them at step 0. trainGenerator also sets the latent statistics.
  trainGenerator(g, ae, mcm, *f.tower, *f.train, f.plans, c, 5, 4);
  // One batch, by hand.
  torch::Generator rng = makeGenerator(4);
  const Batch batch = f.train->sampleBatch(8, c.train.window_frames, rng);
  torch::Tensor latents;
  {
    torch::NoGradGuard no_grad;
    latents = g->normalizeLatents(ae->encode(batch.features));
  }
  std::vector<BodyPlan> plans;
  std::vector<std::string> captions;
  for (int i = 0; i < batch.size(); ++i) {
    plans.push_back(f.plans.at(batch.species[i].item<int64_t>()));
    captions.push_back(batch.captions[i] < 0
                           ? "walk"
                           : f.train->item(batch.clips[i]).captions[batch.captions[i]].text);
  }
  const TextFeatures text = f.tower->encode(captions);
  const torch::Tensor tpose = tposeTensor(batch.bones, plans);
  g->train();
  GeneratorLoss loss = generatorLoss(g, mcm, latents, tpose, text, batch.bones, c, rng);
  REQUIRE(loss.guide.requires_grad());
  CHECK(torch::allclose(loss.total, loss.flow + 0.5 * loss.guide));
  for (torch::Tensor& p : mcm->parameters()) p.mutable_grad().reset();  // left by its training
  g->zero_grad();
  loss.guide.backward();
  // The head and, through h, M-Trans down to its input layer.
  for (const auto& name : {"head.output.weight", "head.blocks.0.fc1.weight", "head.input.weight",
                           "blocks.0.qkv.weight", "token_in.weight", "mask_token"}) {
    INFO(name);
    const torch::Tensor grad = g->named_parameters()[name].grad();
    REQUIRE(grad.defined());
    CHECK(grad.abs().sum().item<double>() > 0);
  }
  for (const torch::Tensor& p : mcm->parameters()) CHECK(!p.grad().defined());

  // The same rng state gives the same loss; guide_weight 0 leaves the flow term alone.
  c.flow.guide_weight = 0;
  torch::Generator r1 = makeGenerator(9), r2 = makeGenerator(9);
  const GeneratorLoss a = generatorLoss(g, mcm, latents, tpose, text, batch.bones, c, r1);
  const GeneratorLoss b = generatorLoss(g, mcm, latents, tpose, text, batch.bones, c, r2);
  CHECK(a.total.item<double>() == b.total.item<double>());
  CHECK(a.guide.item<double>() == 0);
  // An MCM that is not frozen is refused.
  Mcm live = makeMcm(c.mcm, ae, *f.train);
  CHECK_THROWS_WITH(generatorLoss(g, live, latents, tpose, text, batch.bones, c, r1),
                    Catch::Contains("frozen"));
}

TEST_CASE(
    "generator config: mtrans.use_words and use_tpose are booleans, on by default, gen_max_frames",
    "[generator]") {
  const ModelConfig c = builtinModelConfig("default");
  CHECK(c.mtrans.use_words);
  CHECK(c.mtrans.use_tpose);
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("xmogen_gen_config_" + std::to_string(::getpid()) + ".json");
  const auto write = [&](const std::string& mtrans) {
    std::ofstream(path) << R"({"name": "x", "mtrans": )" << mtrans << "}";
  };
  write(R"({"use_words": false, "use_tpose": false})");
  const ModelConfig off = loadModelConfig(path);
  CHECK(!off.mtrans.use_words);
  CHECK(!off.mtrans.use_tpose);
  CHECK(modelConfigJson(off).find("\"use_tpose\": false") != std::string::npos);
  std::ofstream(path) << R"({"name": "x", "train": {"gen_max_frames": 30}})";
  CHECK_THROWS_WITH(loadModelConfig(path),
                    Catch::Contains("train.gen_max_frames: must be a multiple of 4"));
  for (const char* name : {"tiny", "default", "paper"})
    CHECK(builtinModelConfig(name).train.gen_max_frames >= 196);
  write(R"({"use_words": 0})");
  CHECK_THROWS_WITH(loadModelConfig(path),
                    Catch::Contains("mtrans.use_words: expected true or false"));
  std::filesystem::remove(path);
}
