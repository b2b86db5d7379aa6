#include "models/sampler.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "core/rng.h"
#include "models/edit_requests.h"
#include "models/generation_flops.h"
#include "models/token_schedule.h"

using namespace xmogen;

namespace {

ModelConfig tiny() { return builtinModelConfig("tiny"); }

// An untrained generator: deterministic weights and non-trivial latent statistics so that
// normalisation is not the identity.
XMoGenGenerator untrainedGenerator(const ModelConfig& c, int64_t text_width) {
  torch::manual_seed(11);
  XMoGenGenerator gen(c, text_width);
  const int64_t d = c.ae.latent;
  gen->setLatentStatistics(torch::linspace(-0.5, 0.5, d), torch::linspace(0.5, 2.0, d));
  // The head starts with zero output layers (v = 0, DiT-style): perturb every weight so that
  // velocities depend on the token, the time and the text, as a trained head's do.
  torch::NoGradGuard no_grad;
  for (torch::Tensor& p : gen->parameters()) p.add_(torch::randn_like(p) * 0.1);
  return gen;
}

// B captions' features of `words` words each (row b keeps words - b of them, the rest padding).
TextFeatures randomText(int64_t batch, int64_t words, int64_t width, uint64_t seed) {
  torch::manual_seed(static_cast<int64_t>(seed));
  TextFeatures t;
  t.sentence = torch::randn({batch, width});
  t.padding = torch::zeros({batch, words}, torch::kBool);
  for (int64_t b = 0; b < batch; ++b) {
    const int64_t real = std::max<int64_t>(1, words - b);
    t.padding[b].narrow(0, real, words - real).fill_(true);
  }
  t.words = torch::randn({batch, words, width}) * (~t.padding).unsqueeze(-1);
  return t;
}

TextFeatures rows(const TextFeatures& t, int64_t first, int64_t count) {
  return {t.sentence.narrow(0, first, count), t.words.narrow(0, first, count),
          t.padding.narrow(0, first, count)};
}

torch::Tensor tposes(int64_t batch) {
  torch::manual_seed(5);
  return torch::randn({batch, 25, 3}) * 0.3;
}

SamplerOptions options(uint64_t seed, double guidance = 2.0, OdeSolver solver = OdeSolver::kHeun) {
  SamplerOptions o;
  o.iterations = 4;
  o.ode_steps = 3;
  o.solver = solver;
  o.guidance = guidance;
  o.seed = seed;
  return o;
}

SampleRequests requests(const std::vector<int64_t>& tokens, const TextFeatures& text,
                        const torch::Tensor& tpose) {
  SampleRequests r;
  r.tokens = tokens;
  r.text = text;
  r.tpose = tpose;
  return r;
}

bool sameBytes(const torch::Tensor& a, const torch::Tensor& b) {
  return a.sizes() == b.sizes() && a.dtype() == b.dtype() &&
         std::memcmp(a.contiguous().data_ptr(), b.contiguous().data_ptr(), a.nbytes()) == 0;
}

double maxAbsDiff(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>();
}

}  // namespace

TEST_CASE("token schedule: cosine counts, hand-checked", "[sampler]") {
  // 12 * cos(pi/8) = 11.09, 12 * cos(pi/4) = 8.49, 12 * cos(3pi/8) = 4.59.
  CHECK(maskedAfterIteration(12, 4) == std::vector<int>{12, 11, 8, 4, 0});
  CHECK(maskedAfterIteration(3, 1) == std::vector<int>{3, 0});
  CHECK(maskedAfterIteration(0, 3) == std::vector<int>{0, 0, 0, 0});
  // 2 * cos(pi/2 * r/4) = 1.85, 1.41, 0.77: iterations 2 and 4 unmask nothing.
  CHECK(maskedAfterIteration(2, 4) == std::vector<int>{2, 1, 1, 0, 0});
  CHECK_THROWS_AS(maskedAfterIteration(5, 0), std::invalid_argument);
  CHECK_THROWS_AS(maskedAfterIteration(-1, 3), std::invalid_argument);
}

TEST_CASE("token schedule: unmasking order is a seeded permutation", "[sampler]") {
  const std::vector<int> positions{0, 2, 3, 5, 7, 8, 9, 11, 12, 14};
  const std::vector<int> a = unmaskOrder(positions, 1), b = unmaskOrder(positions, 1),
                         c = unmaskOrder(positions, 2);
  CHECK(a == b);
  CHECK(a != c);
  CHECK(std::multiset<int>(a.begin(), a.end()) ==
        std::multiset<int>(positions.begin(), positions.end()));
  CHECK(a != positions);
}

TEST_CASE("token schedule: frame masks and transition layouts", "[sampler]") {
  // Frames 5..12 touch token 1 (4..7), 2 (8..11) and 3 (12..15).
  CHECK(tokensTouchedByFrames(6, {5, 12}) ==
        std::vector<bool>{false, true, true, true, false, false});
  CHECK(tokensTouchedByFrames(6, {0, 0}) ==
        std::vector<bool>{true, false, false, false, false, false});
  CHECK(tokensTouchedByFrames(6, {23, 23}) ==
        std::vector<bool>{false, false, false, false, false, true});
  CHECK_THROWS_WITH(tokensTouchedByFrames(6, {20, 24}), Catch::Contains("[0, 24)"));
  CHECK_THROWS_AS(tokensTouchedByFrames(6, {4, 3}), std::invalid_argument);

  const TransitionLayout t = transitionLayout(5, 30, 6);  // 30 frames -> 8 tokens
  CHECK(t.bridge_tokens == 8);
  CHECK(t.total() == 19);
  const std::vector<bool> known = t.known();
  for (int i = 0; i < 19; ++i) CHECK(known[i] == (i < 5 || i >= 13));
  CHECK(t.bridgeFrames().first == 20);
  CHECK(t.bridgeFrames().last == 51);
  CHECK_THROWS_AS(transitionLayout(0, 8, 3), std::invalid_argument);
  CHECK_THROWS_AS(transitionLayout(3, 0, 3), std::invalid_argument);
}

TEST_CASE("integrateFlow: Heun is exact for a velocity affine in tau, Euler is not", "[sampler]") {
  torch::manual_seed(3);
  const torch::Tensor z0 = torch::randn({5, 7}, torch::kDouble);
  const torch::Tensor a = torch::randn({5, 7}, torch::kDouble),
                      b = torch::randn({5, 7}, torch::kDouble);
  int evaluations = 0;
  const VelocityField field = [&](const torch::Tensor& z, double tau) {
    ++evaluations;
    return a + b * tau + 0 * z;
  };
  // z(1) = z0 + a + b / 2.
  const torch::Tensor exact = z0 + a + 0.5 * b;
  for (int steps : {1, 3, 8}) {
    evaluations = 0;
    CHECK(maxAbsDiff(integrateFlow(field, z0, steps, OdeSolver::kHeun), exact) < 1e-12);
    CHECK(evaluations == 2 * steps);
    evaluations = 0;
    // Left Riemann sum of b * tau: b (N - 1) / (2N), short by b / (2N).
    const torch::Tensor euler = integrateFlow(field, z0, steps, OdeSolver::kEuler);
    CHECK(evaluations == steps);
    CHECK(maxAbsDiff(euler, exact - b / (2.0 * steps)) < 1e-12);
    CHECK(maxAbsDiff(euler, exact) > 0.01 / steps);
  }
  // A velocity that depends on z: dz/dtau = z has z(1) = e z0; Heun is second order.
  const VelocityField grow = [](const torch::Tensor& z, double) { return z; };
  const double e1 = maxAbsDiff(integrateFlow(grow, z0, 10, OdeSolver::kHeun), z0 * std::exp(1.0));
  const double e2 = maxAbsDiff(integrateFlow(grow, z0, 20, OdeSolver::kHeun), z0 * std::exp(1.0));
  CHECK(e1 / e2 > 3.5);
}

TEST_CASE("guidedVelocity: the CFG combination of one batched call", "[sampler]") {
  const ModelConfig c = tiny();
  XMoGenGenerator gen = untrainedGenerator(c, 24);
  gen->eval();
  c10::InferenceMode guard;
  torch::manual_seed(8);
  const int64_t d = gen->latentDim(), w = gen->width();
  const torch::Tensor z = torch::randn({6, d}), hc = torch::randn({6, w}),
                      hu = torch::randn({6, w});
  const torch::Tensor tau = torch::full({6}, 0.25);
  const torch::Tensor vc = gen->velocity(z, tau, hc), vu = gen->velocity(z, tau, hu);
  REQUIRE(maxAbsDiff(vc, vu) > 1e-3);  // the test below could not tell the halves apart otherwise
  CHECK(maxAbsDiff(guidedVelocity(*gen, z, 0.25, hc, hu, 1.0), vc) < 1e-6);
  CHECK(maxAbsDiff(guidedVelocity(*gen, z, 0.25, hc, hu, 1.0 + 1e-7), vc) < 1e-5);
  CHECK(maxAbsDiff(guidedVelocity(*gen, z, 0.25, hc, hu, 0.0), vu) < 1e-5);
  CHECK(maxAbsDiff(guidedVelocity(*gen, z, 0.25, hc, hu, 3.0), vu + 3.0 * (vc - vu)) < 1e-5);
  CHECK(maxAbsDiff(guidedVelocity(*gen, z, 0.25, hc, torch::Tensor(), 3.0), vc) < 1e-6);
}

TEST_CASE("headInference: the fast head equals velocity() within 1e-5", "[sampler]") {
  for (const int64_t blocks : {1, 3}) {
    ModelConfig c = tiny();
    c.flow.blocks = blocks;
    XMoGenGenerator gen = untrainedGenerator(c, 24);
    gen->eval();
    c10::InferenceMode guard;
    torch::manual_seed(9);
    const int64_t d = gen->latentDim(), w = gen->width();
    const torch::Tensor z = torch::randn({7, d}), hc = torch::randn({7, w}),
                        hu = torch::randn({7, w});
    const FlowHeadInference head = gen->headInference();
    for (const double tau : {0.0, 0.3, 1.0}) {
      const torch::Tensor slow =
          gen->velocity(torch::cat({z, z}), torch::full({14}, tau), torch::cat({hc, hu}));
      REQUIRE(slow.abs().max().item<float>() > 0.1);  // a zero head would pass anything
      const torch::Tensor fast = head.velocity(z, tau, head.context(torch::cat({hc, hu})), 2);
      CHECK(maxAbsDiff(fast, slow) < 1e-5);
      CHECK(maxAbsDiff(head.velocity(z, tau, head.context(hc)), slow.narrow(0, 0, 7)) < 1e-5);
    }
  }
}

TEST_CASE("sampler: one iteration equals the ODE of guidedVelocity on velocity() within 1e-5",
          "[sampler]") {
  // With R = 1 every token is generated in the single iteration from its noise block, so the
  // result can be rebuilt from the training-path pieces: hidden(), velocity(), integrateFlow.
  const ModelConfig c = tiny();
  XMoGenGenerator gen = untrainedGenerator(c, 24);
  const int64_t tokens = 6, d = c.ae.latent;
  const SampleRequests r = requests({tokens}, randomText(1, 5, 24, 2), tposes(1));
  for (const OdeSolver solver : {OdeSolver::kEuler, OdeSolver::kHeun}) {
    SamplerOptions o = options(21, 2.5, solver);
    o.iterations = 1;
    const SampleResult fast = Sampler(gen, o).sample(r);
    gen->eval();
    c10::InferenceMode guard;
    Rng rng = Rng::forStream(requestSeed(o.seed, 0), 1);
    std::vector<float> block(static_cast<size_t>(tokens * d));
    for (float& x : block) x = static_cast<float>(rng.normal());
    const torch::Tensor z0 = torch::from_blob(block.data(), {tokens, d}, torch::kFloat).clone();
    const TextMemory memory = TextMemory::concat(gen->encodeText(r.text), gen->nullText(1));
    const torch::Tensor masked = torch::ones({2, tokens}, torch::kBool);
    const torch::Tensor h =
        gen->hidden(torch::zeros({2, tokens, d}), masked, torch::cat({r.tpose, r.tpose}), memory,
                    torch::ones({2, tokens}, torch::kBool));
    const torch::Tensor slow = integrateFlow(
        [&](const torch::Tensor& z, double tau) {
          return guidedVelocity(*gen, z, tau, h[0], h[1], o.guidance);
        },
        z0, o.ode_steps, solver);
    REQUIRE(maxAbsDiff(slow, z0) > 0.1);
    CHECK(maxAbsDiff(fast.tokens[0], slow) < 1e-5);
    gen->train();
  }
}

TEST_CASE("sampler: same seed gives the same bytes, another seed differs", "[sampler]") {
  const ModelConfig c = tiny();
  XMoGenGenerator gen = untrainedGenerator(c, 24);
  const SampleRequests r = requests({9, 6}, randomText(2, 5, 24, 1), tposes(2));
  const SampleResult a = Sampler(gen, options(7)).sample(r);
  const SampleResult b = Sampler(gen, options(7)).sample(r);
  const SampleResult other = Sampler(gen, options(8)).sample(r);
  CHECK(a.tokens.sizes() == torch::IntArrayRef({2, 9, c.ae.latent}));
  CHECK(a.latents.sizes() == torch::IntArrayRef({2, 9, c.ae.latent}));
  CHECK(sameBytes(a.tokens, b.tokens));
  CHECK(sameBytes(a.latents, b.latents));
  CHECK(maxAbsDiff(a.tokens, other.tokens) > 0.1);
  CHECK(torch::isfinite(a.tokens).all().item<bool>());
  // Padding of the shorter request is zero; the latents are the denormalised tokens.
  CHECK(a.valid[1].sum().item<int64_t>() == 6);
  CHECK(a.latents[1].narrow(0, 6, 3).abs().max().item<float>() == 0.0f);
  CHECK(maxAbsDiff(a.latents[0], gen->denormalizeLatents(a.tokens[0])) < 1e-6);
  CHECK(a.iterations_run == 4);
  CHECK_FALSE(a.cancelled);
}

TEST_CASE("sampler: known tokens stay bit-identical under inpainting", "[sampler]") {
  const ModelConfig c = tiny();
  XMoGenGenerator gen = untrainedGenerator(c, 24);
  const int64_t length = 10, d = c.ae.latent;
  torch::manual_seed(21);
  const torch::Tensor clip_latents = torch::randn({1, length, d}) * 1.7 + 0.3;
  const std::vector<bool> touched = tokensTouchedByFrames(length, {10, 21});  // tokens 2..5
  const SampleRequests r =
      inpaintingRequest(clip_latents[0], {10, 21}, tposes(1)[0], randomText(1, 4, 24, 2));
  const torch::Tensor known = r.known;
  CHECK(known.sum().item<int64_t>() == 6);
  std::vector<int64_t> still_masked;
  const SampleResult out = Sampler(gen, options(3)).sample(r, [&](const SampleProgress& p) {
    still_masked.push_back(p.masked.sum().item<int64_t>());
    // Known positions are never masked.
    CHECK_FALSE((p.masked & known).any().item<bool>());
  });
  // 4 unknown tokens, R = 4: floor(4 cos(pi/8)) = 3, floor(4 cos(pi/4)) = 2, floor(4 cos(3pi/8))
  // = 1.
  CHECK(still_masked == std::vector<int64_t>{3, 2, 1, 0});
  for (int64_t i = 0; i < length; ++i) {
    if (touched[i]) {
      CHECK(maxAbsDiff(out.latents[0][i], clip_latents[0][i]) > 0.1);
    } else {
      CHECK(sameBytes(out.latents[0][i], clip_latents[0][i]));
    }
  }
}

TEST_CASE("sampler: a transition keeps A's and B's tokens and generates the bridge", "[sampler]") {
  const ModelConfig c = tiny();
  XMoGenGenerator gen = untrainedGenerator(c, 24);
  torch::manual_seed(22);
  const torch::Tensor a = torch::randn({5, c.ae.latent}), b = torch::randn({4, c.ae.latent}) + 1;
  const torch::Tensor tp = tposes(2);
  const TransitionRequest t =
      transitionRequest(a, b, 10, tp[0], tp[1], randomText(1, 3, 24, 5));  // 3 bridge tokens
  CHECK(t.layout.bridge_tokens == 3);
  CHECK(sameBytes(t.request.tpose[0], tp[0]));
  const SampleResult out = Sampler(gen, options(2)).sample(t.request);
  CHECK(sameBytes(out.latents[0].narrow(0, 0, 5), a));
  CHECK(sameBytes(out.latents[0].narrow(0, 8, 4), b));
  CHECK(out.latents[0].narrow(0, 5, 3).abs().min().item<float>() > 0);
  const TransitionRequest mid = transitionRequest(a, b, 10, tp[0], tp[1], randomText(1, 3, 24, 5),
                                                  TransitionTpose::kMidpoint);
  CHECK(maxAbsDiff(mid.request.tpose[0], 0.5 * (tp[0] + tp[1])) < 1e-7);
  CHECK_THROWS_WITH(
      transitionRequest(a, b.narrow(1, 0, 3), 10, tp[0], tp[1], randomText(1, 3, 24, 5)),
      Catch::Contains("latents_b"));
  CHECK_THROWS_WITH(inpaintingRequest(a, {0, 20}, tp[0], randomText(1, 3, 24, 5)),
                    Catch::Contains("[0, 20)"));
}

TEST_CASE("sampler: each iteration unmasks the cosine-schedule count, tokens are written once",
          "[sampler]") {
  const ModelConfig c = tiny();
  XMoGenGenerator gen = untrainedGenerator(c, 24);
  const SampleRequests r = requests({12, 2}, randomText(2, 5, 24, 3), tposes(2));
  std::vector<std::vector<int64_t>> masked_counts;
  std::vector<torch::Tensor> snapshots, masks;
  const SampleResult out = Sampler(gen, options(5)).sample(r, [&](const SampleProgress& p) {
    masked_counts.push_back({p.masked[0].sum().item<int64_t>(), p.masked[1].sum().item<int64_t>()});
    snapshots.push_back(p.tokens.clone());
    masks.push_back(p.masked.clone());
  });
  REQUIRE(masked_counts.size() == 4);
  const std::vector<int64_t> want0{11, 8, 4, 0}, want1{1, 1, 0, 0};
  for (size_t k = 0; k < 4; ++k) {
    CHECK(masked_counts[k][0] == want0[k]);
    CHECK(masked_counts[k][1] == want1[k]);
  }
  // A token, once generated, keeps its value to the end.
  for (size_t k = 0; k < 4; ++k) {
    const torch::Tensor done = (~masks[k]).unsqueeze(-1).expand_as(out.tokens);
    CHECK(torch::equal(snapshots[k].masked_select(done), out.tokens.masked_select(done)));
  }
}

TEST_CASE("sampler: a batch equals single runs with the per-request seeds", "[sampler]") {
  const ModelConfig c = tiny();
  XMoGenGenerator gen = untrainedGenerator(c, 24);
  const TextFeatures text = randomText(2, 6, 24, 4);
  const torch::Tensor tp = tposes(2);

  SECTION("two equal requests") {
    const TextFeatures same{torch::cat({rows(text, 0, 1).sentence, rows(text, 0, 1).sentence}),
                            torch::cat({rows(text, 0, 1).words, rows(text, 0, 1).words}),
                            torch::cat({rows(text, 0, 1).padding, rows(text, 0, 1).padding})};
    const torch::Tensor tp2 = torch::cat({tp.narrow(0, 0, 1), tp.narrow(0, 0, 1)});
    const SampleResult both = Sampler(gen, options(40)).sample(requests({8, 8}, same, tp2));
    const SampleResult first =
        Sampler(gen, options(40)).sample(requests({8}, rows(text, 0, 1), tp.narrow(0, 0, 1)));
    const SampleResult second =
        Sampler(gen, options(41)).sample(requests({8}, rows(text, 0, 1), tp.narrow(0, 0, 1)));
    const double d0 = maxAbsDiff(both.tokens[0], first.tokens[0]);
    const double d1 = maxAbsDiff(both.tokens[1], second.tokens[0]);
    UNSCOPED_INFO("max |batch - single|: " << d0 << ", " << d1);
    CHECK(d0 < 1e-4);
    CHECK(d1 < 1e-4);
    CHECK(maxAbsDiff(both.tokens[0], both.tokens[1]) > 0.1);  // seeds 40 and 41 differ
  }
  SECTION("two requests of different lengths and texts (padding)") {
    const SampleResult both = Sampler(gen, options(40)).sample(requests({9, 5}, text, tp));
    SampleRequests single = requests({5}, rows(text, 1, 1), tp.narrow(0, 1, 1));
    single.seeds = {requestSeed(40, 1)};
    const SampleResult second = Sampler(gen, options(0)).sample(single);
    const double diff = maxAbsDiff(both.tokens[1].narrow(0, 0, 5), second.tokens[0]);
    UNSCOPED_INFO("max |batch - single| with padding: " << diff);
    CHECK(diff < 1e-4);
  }
  SECTION("the linear guidance schedule weighs each request by its own tokens known") {
    SamplerOptions linear = options(40);
    linear.guidance_schedule = GuidanceSchedule::kLinear;
    const SampleResult both = Sampler(gen, linear).sample(requests({9, 5}, text, tp));
    SampleRequests single = requests({5}, rows(text, 1, 1), tp.narrow(0, 1, 1));
    single.seeds = {requestSeed(40, 1)};
    linear.seed = 0;
    const double diff =
        maxAbsDiff(both.tokens[1].narrow(0, 0, 5), Sampler(gen, linear).sample(single).tokens[0]);
    UNSCOPED_INFO("max |batch - single| under the linear schedule: " << diff);
    CHECK(diff < 1e-4);
  }
}

TEST_CASE("sampler: omega = 1 (conditional only) matches the batched CFG path at omega = 1",
          "[sampler]") {
  const ModelConfig c = tiny();
  XMoGenGenerator gen = untrainedGenerator(c, 24);
  const SampleRequests r = requests({8, 6}, randomText(2, 5, 24, 6), tposes(2));
  const SampleResult cond_only = Sampler(gen, options(9, 1.0)).sample(r);
  // 1 + 1e-7 runs the [cond; uncond] batch and combines; with swapped halves it would be v_u.
  const SampleResult cfg = Sampler(gen, options(9, 1.0 + 1e-7)).sample(r);
  const SampleResult uncond = Sampler(gen, options(9, 0.0)).sample(r);
  const double diff = maxAbsDiff(cond_only.tokens, cfg.tokens);
  UNSCOPED_INFO("omega 1 vs CFG path: " << diff);
  CHECK(diff < 1e-4);
  CHECK(maxAbsDiff(cond_only.tokens, uncond.tokens) > 1e-2);
}

TEST_CASE("sampler: the linear guidance schedule weights each iteration by the tokens known",
          "[sampler]") {
  CHECK(scheduledGuidance(3.0, GuidanceSchedule::kLinear, 5, 10) == 2.0);
  CHECK(scheduledGuidance(3.0, GuidanceSchedule::kLinear, 10, 10) == 3.0);
  CHECK(scheduledGuidance(3.0, GuidanceSchedule::kConstant, 1, 10) == 3.0);
  CHECK(parseGuidanceSchedule(guidanceScheduleName(GuidanceSchedule::kLinear)) ==
        GuidanceSchedule::kLinear);
  CHECK_THROWS_WITH(parseGuidanceSchedule("cubic"), Catch::Contains("cubic"));

  const ModelConfig c = tiny();
  XMoGenGenerator gen = untrainedGenerator(c, 24);
  const SampleRequests r = requests({12}, randomText(1, 5, 24, 4), tposes(1));
  SamplerOptions constant = options(3, 3.0);
  SamplerOptions linear = constant;
  linear.guidance_schedule = GuidanceSchedule::kLinear;
  const auto after_first = [&](const SamplerOptions& o) {
    torch::Tensor first;
    Sampler(gen, o).sample(r, [&](const SampleProgress& p) {
      if (p.iteration == 1) first = p.tokens.clone();
    });
    return first;
  };
  // Iteration 1 of 4 generates 1 of the 12 tokens (the cosine counts above): under the linear
  // schedule it is what a constant weight of 1 + 2 / 12 generates there.
  SamplerOptions first_weight = constant;
  first_weight.guidance = 1.0 + 2.0 / 12.0;
  CHECK(maxAbsDiff(after_first(linear), after_first(first_weight)) < 1e-6);
  CHECK(maxAbsDiff(after_first(linear), after_first(constant)) > 1e-3);
  // The whole sample differs from the constant schedule's, and stays finite.
  const SampleResult a = Sampler(gen, constant).sample(r), b = Sampler(gen, linear).sample(r);
  CHECK(maxAbsDiff(a.tokens, b.tokens) > 1e-3);
  CHECK(torch::isfinite(b.tokens).all().item<bool>());
  // With one iteration every token is known after it: the full weight, as constant.
  constant.iterations = linear.iterations = 1;
  CHECK(maxAbsDiff(Sampler(gen, constant).sample(r).tokens, Sampler(gen, linear).sample(r).tokens) <
        1e-6);
  // The config's schedule reaches the sampler.
  ModelConfig scheduled = c;
  scheduled.sample.guidance_schedule = "linear";
  CHECK(SamplerOptions::fromConfig(scheduled.sample).guidance_schedule ==
        GuidanceSchedule::kLinear);
  CHECK(SamplerOptions::fromConfig(c.sample).guidance_schedule == GuidanceSchedule::kConstant);
}

TEST_CASE("sampler: temperature 0 starts every token at the noise mean", "[sampler]") {
  const ModelConfig c = tiny();
  XMoGenGenerator gen = untrainedGenerator(c, 24);
  const SampleRequests r = requests({6}, randomText(1, 4, 24, 7), tposes(1));
  SamplerOptions cold = options(1, 2.0, OdeSolver::kEuler);
  cold.temperature = 0.0;
  SamplerOptions cold_other_seed = cold;
  cold_other_seed.seed = 2;
  cold_other_seed.iterations = 1;  // no order effects: every token in one iteration
  cold.iterations = 1;
  // Row order of the head batch differs with the order seed: equal up to float rounding.
  CHECK(maxAbsDiff(Sampler(gen, cold).sample(r).tokens,
                   Sampler(gen, cold_other_seed).sample(r).tokens) < 1e-5);
  SamplerOptions warm = cold;
  warm.temperature = 1.0;
  CHECK(maxAbsDiff(Sampler(gen, cold).sample(r).tokens, Sampler(gen, warm).sample(r).tokens) > 0.1);
}

TEST_CASE("sampler: cancel, progress, eval mode restored", "[sampler]") {
  const ModelConfig c = tiny();
  XMoGenGenerator gen = untrainedGenerator(c, 24);
  gen->train();
  const SampleRequests r = requests({8}, randomText(1, 4, 24, 8), tposes(1));
  std::atomic<bool> cancel{false};
  std::vector<int> seen;
  const SampleResult out = Sampler(gen, options(1))
                               .sample(
                                   r,
                                   [&](const SampleProgress& p) {
                                     seen.push_back(p.iteration);
                                     CHECK(p.iterations == 4);
                                     if (p.iteration == 2) cancel = true;
                                   },
                                   &cancel);
  CHECK(out.cancelled);
  CHECK(out.iterations_run == 2);
  CHECK(seen == std::vector<int>{1, 2});
  CHECK(gen->is_training());
  // floor(8 cos(pi/4)) = 5 still unknown: their latents are zero.
  CHECK((out.latents[0].abs().sum(-1) == 0).sum().item<int64_t>() == 5);
}

TEST_CASE("sampler: bad options and requests are refused, naming the field", "[sampler]") {
  const ModelConfig c = tiny();
  XMoGenGenerator gen = untrainedGenerator(c, 24);
  SamplerOptions bad = options(1);
  bad.iterations = 0;
  CHECK_THROWS_WITH(Sampler(gen, bad), Catch::Contains("iterations"));
  bad = options(1);
  bad.temperature = -1;
  CHECK_THROWS_WITH(Sampler(gen, bad), Catch::Contains("temperature"));
  CHECK_THROWS_WITH(parseOdeSolver("rk4"), Catch::Contains("rk4"));
  CHECK(SamplerOptions::fromConfig(c.sample).solver == OdeSolver::kEuler);
  CHECK(SamplerOptions::fromConfig(builtinModelConfig("default").sample).iterations == 10);
  ModelConfig cooled = c;  // the config's noise scale reaches the sampler
  cooled.sample.temperature = 0.55;
  CHECK(SamplerOptions::fromConfig(cooled.sample).temperature == 0.55);

  const Sampler s(gen, options(1));
  const TextFeatures text = randomText(2, 4, 24, 9);
  CHECK_THROWS_WITH(s.sample(requests({}, text, tposes(2))), Catch::Contains("tokens"));
  CHECK_THROWS_WITH(s.sample(requests({4, 0}, text, tposes(2))), Catch::Contains("tokens[1]"));
  CHECK_THROWS_WITH(s.sample(requests({4, 4}, text, torch::zeros({2, 24, 3}))),
                    Catch::Contains("tpose"));
  CHECK_THROWS_WITH(s.sample(requests({4, 4, 4}, text, tposes(3))), Catch::Contains("text"));
  SampleRequests r = requests({4, 3}, text, tposes(2));
  r.known = torch::zeros({2, 4}, torch::kBool);
  CHECK_THROWS_WITH(s.sample(r), Catch::Contains("both"));
  r.known_latents = torch::zeros({2, 4, c.ae.latent + 1});
  CHECK_THROWS_WITH(s.sample(r), Catch::Contains("known_latents"));
  r.known_latents = torch::zeros({2, 4, c.ae.latent});
  r.seeds = {1};
  CHECK_THROWS_WITH(s.sample(r), Catch::Contains("seeds"));
}

TEST_CASE("generationFlops: a hand count of the tiny config", "[sampler]") {
  ModelConfig c = tiny();  // W 64, 2 layers, FFN 128, d 16, head 64 x 2 blocks, text 32; R 4, N 4
  // L = 8 tokens, 5 words: S = 9 (T-pose token), M = 6 memory entries (s + words).
  // Text: 2 layers x (K + V) 32 x 64 over 6 + 1 (null) entries = 57,344 MACs.
  // hidden(): token_in 8x16x64 = 8,192, tpose_in 76x64 = 4,864; per layer qkv 9x64x192 +
  // self_out 9x64x64 + cross_q, cross_out 2x9x64x64 = 221,184, self QK^T, AV 2x9x9x64 = 10,368,
  // cross 2x9x6x64 = 6,912, FFN 2x9x64x128 = 147,456 -> 385,920; total 784,896 per pass.
  // Head per token: input 16x64, condition 64x64, time 256x64 + 64x64, blocks 2x(192+64+64)x64,
  // final modulation 64x128, output 64x16 = 75,776.
  // Euler, omega 2: 4 passes x 2 halves, 8 tokens x 4 steps x 2 halves.
  const double macs = 57344.0 + 4 * 2 * 784896.0 + 8 * 4 * 2 * 75776.0;
  const GenerationFlops f = generationFlopsBreakdown(c, 8, 5);
  CHECK(f.text == 2 * 57344.0);
  CHECK(f.transformer == 2 * 4 * 2 * 784896.0);
  CHECK(f.head == 2 * 8 * 4 * 2 * 75776.0);
  CHECK(generationFlops(c, 8, 5) == 2 * macs);

  // The head count is the weights of the head's Linear layers, each applied once per token.
  XMoGenGenerator gen(c, c.text.width);
  double head_weights = 0;
  for (const auto& p : gen->named_parameters()) {
    if (p.key().rfind("head.", 0) == 0 && p.value().dim() == 2) head_weights += p.value().numel();
  }
  CHECK(head_weights == 75776.0);

  // Heun doubles the head; omega 1 drops the unconditional half and the null memory.
  c.sample.solver = "heun";
  CHECK(generationFlopsBreakdown(c, 8, 5).head == 2 * f.head);
  c.sample.guidance = 1.0;
  CHECK(generationFlopsBreakdown(c, 8, 5).transformer == f.transformer / 2);
  CHECK(generationFlopsBreakdown(c, 8, 5).text == 2 * 2 * 2 * 32 * 64 * 6.0);
  // 2 tokens, R = 4: only iterations 1 and 3 unmask anything (schedule 2, 1, 1, 0, 0).
  c.sample.guidance = 2.0;
  CHECK(generationFlopsBreakdown(c, 2, 5).transformer ==
        2 * 2 * 2 *
            (2 * 16 * 64 + 76 * 64 +
             2 * (6 * 3 * 4096 + 2 * 9 * 64 + 2 * 3 * 6 * 64 + 2 * 3 * 64 * 128.0)));
  CHECK_THROWS_AS(generationFlops(c, 0, 5), std::invalid_argument);

  // AdaLN text mode (the MARDM-like baseline): per block 6 modulations of 64 from s (32), for
  // the conditional and the null half: 2 x 6 x 32 x 64 x 2 = 49,152 MACs; no cross-attention:
  // per layer 4 x 9 x 64^2 + 10,368 + 147,456 = 305,280; per pass 8,192 + 4,864 + 2 x 305,280.
  ModelConfig a = tiny();
  a.mtrans.text_mode = "adaln";
  const GenerationFlops fa = generationFlopsBreakdown(a, 8, 5);
  CHECK(fa.text == 2 * 49152.0);
  CHECK(fa.transformer == 2 * 4 * 2 * 623616.0);
  CHECK(fa.head == f.head);
}

// Not a test: `xmogen_models_tests "[.bench]"` prints seconds per 196-frame generation with
// untrained weights at the tiny and default sizes and each config's R, N, solver and omega.
TEST_CASE("sampler bench: one 196-frame generation", "[.bench]") {
  if (const char* t = std::getenv("XMOGEN_THREADS")) torch::set_num_threads(std::atoi(t));
  for (const char* name : {"tiny", "default"}) {
    const ModelConfig c = builtinModelConfig(name);
    XMoGenGenerator gen(c, c.text.width);
    const int64_t tokens = 196 / kFramesPerToken, words = 12;
    const SampleRequests r = requests({tokens}, randomText(1, words, c.text.width, 1), tposes(1));
    // XMOGEN_BATCH=B times a batch of B equal requests (seconds per motion = median / B).
    const char* batch_env = std::getenv("XMOGEN_BATCH");
    const int64_t batch = batch_env ? std::max(1, std::atoi(batch_env)) : 1;
    const TextFeatures one = r.text;
    const SampleRequests rb = requests(std::vector<int64_t>(batch, tokens),
                                       {one.sentence.expand({batch, -1}).contiguous(),
                                        one.words.expand({batch, -1, -1}).contiguous(),
                                        one.padding.expand({batch, -1}).contiguous()},
                                       r.tpose.expand({batch, -1, -1}).contiguous());
    SamplerOptions o = SamplerOptions::fromConfig(c.sample);
    const Sampler sampler(gen, o);
    sampler.sample(rb);  // warm-up
    std::vector<double> seconds;
    for (int run = 0; run < 5; ++run) {
      const auto start = std::chrono::steady_clock::now();
      sampler.sample(rb);
      seconds.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(seconds.begin(), seconds.end());
    // Where the time goes: the sampler's hidden() passes (2 rows for CFG) and head calls
    // (2 x the tokens of one iteration), timed alone.
    double hidden_s = 0, head_s = 0;
    {
      c10::InferenceMode guard;
      gen->eval();
      const TextMemory memory = TextMemory::concat(gen->encodeText(r.text), gen->nullText(1));
      const torch::Tensor z = torch::zeros({2, tokens, gen->latentDim()});
      const torch::Tensor masked = torch::ones({2, tokens}, torch::kBool);
      const torch::Tensor tp = torch::cat({r.tpose, r.tpose});
      const int64_t rows = 2 * ((tokens + o.iterations - 1) / o.iterations);
      const torch::Tensor zt = torch::zeros({rows, gen->latentDim()}),
                          tau = torch::full({rows}, 0.5);
      const torch::Tensor h = torch::zeros({rows, gen->width()});
      auto start = std::chrono::steady_clock::now();
      for (int i = 0; i < 10; ++i) gen->hidden(z, masked, tp, memory);
      hidden_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / 10;
      start = std::chrono::steady_clock::now();
      for (int i = 0; i < 50; ++i) gen->velocity(zt, tau, h);
      head_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / 50;
    }
    const int evaluations = (o.solver == OdeSolver::kHeun ? 2 : 1) * o.ode_steps;
    WARN(name << ": one hidden() pass on 2 rows " << hidden_s * 1e3 << " ms (x" << o.iterations
              << " = " << hidden_s * o.iterations << " s); one head call on "
              << 2 * ((tokens + o.iterations - 1) / o.iterations) << " rows " << head_s * 1e3
              << " ms (x" << o.iterations * evaluations << " = "
              << head_s * o.iterations * evaluations << " s)");
    const double flops = generationFlops(c, tokens, words);
    WARN(name << ": R " << o.iterations << " N " << o.ode_steps << " " << odeSolverName(o.solver)
              << " omega " << o.guidance << ", batch " << batch << ", threads "
              << torch::get_num_threads() << ": " << seconds[2] / batch
              << " s per motion (median; min " << seconds[0] / batch << "), " << flops / 1e9
              << " GFLOP per motion, " << flops * batch / seconds[2] / 1e9 << " GFLOP/s");
  }
}

TEST_CASE("sampler options: guidance and temperature have a range, and its ends are accepted",
          "[sampler]") {
  SamplerOptions o;
  for (double g : {0.0, 1.0, SamplerOptions::kMaxGuidance}) {
    o.guidance = g;
    CHECK_NOTHROW(o.validate());
  }
  for (double g : {-0.5, SamplerOptions::kMaxGuidance * 1.01, 1e10,
                   std::numeric_limits<double>::quiet_NaN()}) {
    o.guidance = g;
    CHECK_THROWS_WITH(o.validate(), Catch::Contains("guidance must be in [0, 100]"));
  }
  o.guidance = 3;
  for (double t : {0.0, 0.5, SamplerOptions::kMaxTemperature}) {
    o.temperature = t;
    CHECK_NOTHROW(o.validate());
  }
  for (double t : {-1.0, 10.5, 1e30, std::numeric_limits<double>::infinity()}) {
    o.temperature = t;
    CHECK_THROWS_WITH(o.validate(), Catch::Contains("temperature must be in [0, 10]"));
  }
}
