// The MARDM-like text path of the generator (mtrans.text_mode "adaln", models/generator.h): no
// cross-attention, the sentence feature modulating every block, and the default "cross" mode
// left exactly as it was (the other generator and sampler tests run it unchanged).
#include <catch2/catch.hpp>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "models/ae_test_helpers.h"
#include "models/ae_test_zoo.h"
#include "models/gen_training.h"
#include "models/generator.h"
#include "models/sampler.h"
#include "models/text_encoder.h"
#include "models/tokenizer.h"

using namespace xmogen;

namespace {

constexpr int64_t kTextWidth = 24;

ModelConfig adalnConfig() {
  ModelConfig c = test::tinyConfig();
  c.mtrans.text_mode = "adaln";
  return c;
}

TextFeatures randomText(int64_t batch, int64_t words) {
  TextFeatures t;
  t.sentence = torch::randn({batch, kTextWidth});
  t.words = torch::randn({batch, words, kTextWidth});
  t.padding = torch::zeros({batch, words}, torch::kBool);
  return t;
}

// Every weight perturbed: the zero-initialised modulation would otherwise make the text
// invisible, which is the right start for training but hides the text path from these checks.
XMoGenGenerator perturbedGenerator(const ModelConfig& c) {
  torch::manual_seed(3);
  XMoGenGenerator g(c, kTextWidth);
  torch::NoGradGuard no_grad;
  for (torch::Tensor& p : g->parameters()) p.add_(torch::randn_like(p) * 0.1);
  g->eval();
  return g;
}

// Of M-Trans itself, not the flow head (whose blocks are AdaLN in both modes).
bool isMTrans(const std::string& key) { return key.rfind("head.", 0) != 0; }

bool hasParameter(const XMoGenGenerator& g, const std::string& part) {
  for (const auto& p : g->named_parameters())
    if (isMTrans(p.key()) && p.key().find(part) != std::string::npos) return true;
  return false;
}

bool sameBytes(const torch::Tensor& a, const torch::Tensor& b) {
  return a.sizes() == b.sizes() &&
         std::memcmp(a.contiguous().data_ptr(), b.contiguous().data_ptr(), a.nbytes()) == 0;
}

}  // namespace

TEST_CASE("generator adaln: the shipped configs stay cross, each mode builds only its modules",
          "[generator][adaln]") {
  for (const char* name : {"tiny", "default", "paper"})
    CHECK(builtinModelConfig(name).mtrans.text_mode == "cross");
  XMoGenGenerator cross(test::tinyConfig(), kTextWidth), adaln(adalnConfig(), kTextWidth);
  CHECK(hasParameter(cross, "cross_k"));
  CHECK_FALSE(hasParameter(cross, "modulation"));
  CHECK_FALSE(hasParameter(cross, "condition_in"));
  CHECK_FALSE(hasParameter(adaln, "cross_"));
  CHECK(hasParameter(adaln, "blocks.0.modulation.weight"));
  CHECK(hasParameter(adaln, "condition_in.weight"));
  // adaLN-Zero: every block starts as the identity.
  for (const auto& p : adaln->named_parameters())
    if (isMTrans(p.key()) && p.key().find("modulation") != std::string::npos)
      CHECK(p.value().abs().max().item<float>() == 0.0f);
  ModelConfig bad = test::tinyConfig();
  bad.mtrans.text_mode = "film";
  CHECK_THROWS_WITH(XMoGenGenerator(bad, kTextWidth), Catch::Contains("mtrans.text_mode"));
}

TEST_CASE("generator adaln: s conditions every position, W is never read, null rows agree",
          "[generator][adaln]") {
  XMoGenGenerator g = perturbedGenerator(adalnConfig());
  torch::manual_seed(1);
  const TextFeatures text = randomText(3, 5);
  const torch::Tensor tokens = torch::randn({3, 7, 16});
  const torch::Tensor masked = torch::rand({3, 7}) < 0.5;
  const torch::Tensor tpose = torch::randn({3, 25, 3}) * 0.3;
  const TextMemory memory = g->encodeText(text);
  CHECK(memory.keys.empty());
  REQUIRE(memory.modulations.size() == 2);
  CHECK(memory.modulations[0].sizes() == torch::IntArrayRef({3, 6, 64}));
  const torch::Tensor h = g->hidden(tokens, masked, tpose, memory);
  CHECK(h.sizes() == torch::IntArrayRef({3, 7, 64}));

  // Other words (and no words at all): the same bytes.
  TextFeatures other_words = text;
  other_words.words = torch::randn_like(text.words);
  CHECK(sameBytes(g->hidden(tokens, masked, tpose, g->encodeText(other_words)), h));
  TextFeatures no_words{text.sentence, {}, {}};
  CHECK(sameBytes(g->hidden(tokens, masked, tpose, g->encodeText(no_words)), h));
  // Another sentence feature moves every position of its row, and only that row.
  TextFeatures other_s = text;
  other_s.sentence = text.sentence.clone();
  other_s.sentence[1] = torch::randn({kTextWidth});
  const torch::Tensor moved = g->hidden(tokens, masked, tpose, g->encodeText(other_s));
  CHECK((moved[0] - h[0]).abs().max().item<float>() < 1e-6f);
  CHECK((moved[1] - h[1]).abs().amax(1).min().item<float>() > 1e-4f);

  // A dropped row is the null condition; concat and select line rows up as for cross memories.
  const torch::Tensor drop = torch::tensor({false, true, false});
  const torch::Tensor dropped = g->hidden(tokens, masked, tpose, g->encodeText(text, drop));
  const torch::Tensor null = g->hidden(tokens, masked, tpose, g->nullText(3));
  CHECK((dropped[1] - null[1]).abs().max().item<float>() < 1e-6f);
  CHECK((dropped[0] - h[0]).abs().max().item<float>() < 1e-6f);
  const TextMemory both = TextMemory::concat(memory, g->nullText(3));
  const torch::Tensor pair = g->hidden(torch::cat({tokens, tokens}), torch::cat({masked, masked}),
                                       torch::cat({tpose, tpose}), both);
  CHECK((pair.slice(0, 0, 3) - h).abs().max().item<float>() < 1e-5f);
  CHECK((pair.slice(0, 3) - null).abs().max().item<float>() < 1e-5f);
  const TextMemory second = memory.select(torch::tensor({int64_t{2}}));
  CHECK((g->hidden(tokens.slice(0, 2), masked.slice(0, 2), tpose.slice(0, 2), second) - h[2])
            .abs()
            .max()
            .item<float>() < 1e-5f);

  // A cross memory is refused by an AdaLN generator (and the other way round), naming the mode.
  XMoGenGenerator cross = perturbedGenerator(test::tinyConfig());
  CHECK_THROWS_WITH(g->hidden(tokens, masked, tpose, cross->encodeText(text)),
                    Catch::Contains("AdaLN"));
  CHECK_THROWS_WITH(cross->hidden(tokens, masked, tpose, memory),
                    Catch::Contains("cross-attention"));
}

namespace {

// The small zoo's train split, a frozen untrained text tower and briefly trained stage-1 parts
// (as in generator_test.cpp).
struct AdalnFixture {
  ModelConfig config = adalnConfig();
  std::unique_ptr<MotionData> train;
  std::unique_ptr<TransformerTextTower> tower;
  MotionAe ae{nullptr};
  Mcm mcm{nullptr};
  std::vector<BodyPlan> plans;
};

const AdalnFixture& fixture() {
  static const AdalnFixture fixture = [] {
    AdalnFixture f;
    // The MARDM-like baseline: AdaLN text, no T-pose token, no MCM guidance, so the loss is the
    // flow loss alone.
    f.config.mtrans.use_tpose = false;
    f.config.flow.guide_weight = 0;
    const Dataset& zoo = test::aeTestZoo();
    const FeatureStats stats = zoo.readStats();
    f.train = std::make_unique<MotionData>(MotionData::load(zoo, "train", stats));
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
    trainMcm(f.mcm, f.ae, *f.train, f.config.train, 20, 5);
    freezeModule(*f.ae);
    freezeModule(*f.mcm);
    f.plans = speciesPlans(*f.train, zoo.species());
    return f;
  }();
  return fixture;
}

}  // namespace

TEST_CASE("generator adaln: the MARDM-like generator's flow loss falls by half, sampling repeats",
          "[generator][adaln][training]") {
  const AdalnFixture& f = fixture();
  torch::manual_seed(11);
  XMoGenGenerator g(f.config, f.tower->width());
  MotionAe ae = f.ae;
  Mcm mcm = f.mcm;
  const TrainHistory h = trainGenerator(g, ae, mcm, *f.tower, *f.train, f.plans, f.config,
                                        f.config.train.gen_steps, 11);
  const double head = test::headMean(h.loss, 10), tail = test::tailMean(h.loss, 10);
  WARN("adaln flow loss " << head << " -> " << tail << " over " << h.loss.size() << " steps, "
                          << h.seconds_per_step << " s/step");
  CHECK(tail < 0.5 * head);
  // Training moved the modulation away from zero: the text reaches the blocks.
  double modulation = 0;
  for (const auto& p : g->named_parameters())
    if (isMTrans(p.key()) && p.key().find("modulation.weight") != std::string::npos)
      modulation = std::max(modulation, p.value().abs().max().item<double>());
  CHECK(modulation > 1e-3);

  // Sampling with guidance (the null condition's modulation in the same batch): the same seed
  // gives the same bytes, another seed other tokens.
  SamplerOptions o = SamplerOptions::fromConfig(f.config.sample);
  o.seed = 4;
  SampleRequests r;
  r.tokens = {10, 7};
  r.text = f.tower->encode({"a cat walks forward", "a horse jumps"});
  r.tpose = torch::randn({2, 25, 3}) * 0.3;  // required by the sampler, unused without use_tpose
  const SampleResult a = Sampler(g, o).sample(r), b = Sampler(g, o).sample(r);
  o.seed = 5;
  const SampleResult c = Sampler(g, o).sample(r);
  CHECK(o.guidance != 1.0);
  CHECK(sameBytes(a.latents, b.latents));
  CHECK(torch::isfinite(a.latents).all().item<bool>());
  CHECK((a.tokens - c.tokens).abs().max().item<float>() > 0.1f);
  // Another caption, the same seeds: another motion (the sentence feature conditions it).
  r.text = f.tower->encode({"a giraffe turns around", "a dog sits down"});
  o.seed = 4;
  const SampleResult d = Sampler(g, o).sample(r);
  CHECK((a.tokens - d.tokens).abs().max().item<float>() > 1e-3f);
}
