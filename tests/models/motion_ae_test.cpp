#include "models/motion_ae.h"

#include <catch2/catch.hpp>

#include "core/species_table.h"
#include "core/zoo.h"
#include "models/ae_test_helpers.h"
#include "models/ae_test_zoo.h"
#include "models/ae_training.h"
#include "models/feature_decoder.h"

using namespace xmogen;

TEST_CASE("ae: T/4 latent tokens of width d, reconstructions of T rows", "[ae]") {
  const ModelConfig c = test::tinyConfig();
  torch::manual_seed(0);
  MotionAe ae(c.ae, FeatureStats{});
  const torch::Tensor x = torch::randn({3, 32, kFeatureDim});
  const torch::Tensor z = ae->encode(x);
  CHECK(z.sizes() == torch::IntArrayRef({3, 8, c.ae.latent}));
  CHECK(ae->decode(z).sizes() == x.sizes());
  const AeOutput out = ae->forward(x);
  CHECK(out.loss.dim() == 0);
  CHECK(out.commitment.item<double>() == 0.0);
  CHECK_THROWS_WITH(ae->encode(torch::randn({1, 30, kFeatureDim})),
                    Catch::Contains("multiple of 4"));
  CHECK_THROWS_WITH(ae->decode(torch::randn({1, 8, c.ae.latent + 1})),
                    Catch::Contains("latents (B, L, 16)"));
  MotionAeConfig bad = c.ae;
  bad.bottleneck = "lfq";
  CHECK_THROWS_WITH(MotionAe(bad, FeatureStats{}), Catch::Contains("none, vq, fsq, rvq"));
}

TEST_CASE("ae: the loss falls by at least half and the same seed gives the same history", "[ae]") {
  const Dataset& zoo = test::aeTestZoo();
  const MotionData train = MotionData::load(zoo, "train", zoo.readStats());
  const ModelConfig c = test::tinyConfig();
  auto run = [&] {
    torch::manual_seed(5);
    MotionAe ae(c.ae, train.stats());
    return trainMotionAe(ae, train, c.train, 60, 5);
  };
  const TrainHistory a = run();
  const TrainHistory b = run();
  INFO("loss " << a.loss.front() << " -> " << a.loss.back() << ", " << a.seconds_per_step * 1000
               << " ms/step");
  CHECK(test::tailMean(a.loss, 5) < 0.5 * test::headMean(a.loss, 5));
  CHECK(a.loss == b.loss);
}

TEST_CASE("ae: reconstructs held-out clips 10x better than the mean clip", "[ae]") {
  const Dataset& zoo = test::aeTestZoo();
  const FeatureStats stats = zoo.readStats();
  const MotionData train = MotionData::load(zoo, "train", stats);
  const ModelConfig c = test::tinyConfig();
  torch::manual_seed(1);
  MotionAe ae(c.ae, stats);
  // 800 steps (~6 s): at the config's 150 the tiny AE is at ~7x, at 400 ~11x, at 800 ~16x.
  const TrainHistory h = trainMotionAe(ae, train, c.train, 800, 1);
  for (const char* split : {"val", "test"}) {
    const MotionData held_out = MotionData::load(zoo, split, stats);
    const ReconstructionReport r = evaluateReconstruction(ae, held_out, train);
    INFO(split << ": AE MSE " << r.ae_mse << ", mean-clip MSE " << r.mean_clip_mse << " over "
               << r.clips << " clips; train loss " << h.loss.front() << " -> " << h.loss.back());
    CHECK(r.ae_mse * 10 < r.mean_clip_mse);
  }
}

TEST_CASE("ae: group-balanced weighting gives each feature group a quarter of the loss", "[ae]") {
  const ModelConfig c = test::tinyConfig();
  torch::manual_seed(4);
  MotionAe uniform(c.ae, FeatureStats{});
  torch::manual_seed(4);
  MotionAe balanced(c.ae, FeatureStats{}, ReconWeighting::kGroupBalanced);
  const torch::Tensor x = torch::randn({2, 16, kFeatureDim});
  torch::NoGradGuard no_grad;
  const AeOutput u = uniform->forward(x), b = balanced->forward(x);
  REQUIRE(torch::equal(u.x_hat, b.x_hat));  // same weights, only the loss differs
  const torch::Tensor err = (u.x_hat - x).pow(2).mean(std::vector<int64_t>{0, 1});  // (76,)
  CHECK(u.recon.item<double>() == Approx(err.mean().item<double>()).epsilon(1e-5));
  double expected = 0;
  for (const auto& g : kFeatureGroups)
    expected += err.slice(0, g[0], g[1]).mean().item<double>() / 4;
  CHECK(b.recon.item<double>() == Approx(expected).epsilon(1e-5));
}

TEST_CASE("ae: named parameters and buffers carry the whole model (VQ codebook included)", "[ae]") {
  const Dataset& zoo = test::aeTestZoo();
  const MotionData train = MotionData::load(zoo, "train", zoo.readStats());
  const ModelConfig c = test::tinyConfig("vq");
  torch::manual_seed(6);
  MotionAe trained(c.ae, train.stats());
  trainMotionAe(trained, train, c.train, 5, 6);
  torch::manual_seed(99);
  MotionAe fresh(c.ae, FeatureStats{});
  {
    torch::NoGradGuard no_grad;
    const auto src_p = trained->named_parameters(), src_b = trained->named_buffers();
    for (auto& p : fresh->named_parameters()) p.value().copy_(src_p[p.key()]);
    for (auto& b : fresh->named_buffers()) b.value().copy_(src_b[b.key()]);
  }
  CHECK(trained->named_buffers().contains("feature_mean"));
  CHECK(trained->named_buffers().contains("bottleneck.codebook"));
  fresh->eval();
  trained->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor x = train.wholeClip(0).features;
  CHECK(torch::equal(fresh->decode(fresh->encode(x)), trained->decode(trained->encode(x))));
  CHECK(torch::equal(fresh->featureDecoder().mean(), trained->featureDecoder().mean()));
}

namespace {

// A dog's zoo walk as raw features (1, T, 76): its planted paws stand exactly still.
torch::Tensor dogWalkFeatures() {
  const Species& s = builtinSpecies().at("dog_labrador");
  ActionSpec walk;
  walk.kind = ActionKind::kWalk;
  walk.duration_s = 3;
  walk.speed_mps = s.gait.walk_speed_mps;
  Rng rng(5);
  const MotionFeatures f = encodeFeatures(synthesizeMotion(s, {walk}, rng));
  return torch::from_blob(const_cast<float*>(f.values.data()), {1, f.rows, kFeatureDim},
                          torch::kFloat32)
      .clone();
}

}  // namespace

TEST_CASE("ae: the foot-contact loss is the squared speed of feet the ground truth plants",
          "[ae]") {
  const FeatureDecoder raw(torch::zeros({kFeatureDim}), torch::ones({kFeatureDim}));
  const torch::Tensor x = dogWalkFeatures();
  // A perfect reconstruction moves only as the ground truth does within its contacts: a planted
  // paw not at all, a hock rolling over it by less than the contact rule's 5 mm/frame, so the
  // loss is below (0.1 m/s)^2.
  const double perfect = footContactLoss(raw, x, x).item<double>();
  CHECK(perfect < 0.01);
  // The whole body drifting 1 cm per frame forward (root velocity z, in the facing frame) slides
  // every planted joint by a further 0.2 m/s: about (0.2 m/s)^2 more.
  torch::Tensor drift = x.clone();
  drift.index({torch::indexing::Slice(), torch::indexing::Slice(), kRootVelocityFeature + 1}) +=
      0.01;
  drift.requires_grad_(true);
  const torch::Tensor loss = footContactLoss(raw, drift, x);
  CHECK(loss.item<double>() - perfect == Approx(0.04).epsilon(0.25));
  loss.backward();
  CHECK(torch::isfinite(drift.grad()).all().item<bool>());
  CHECK(drift.grad().abs().sum().item<double>() > 0);
  // A ground truth that never stands still has no contacts, so nothing to hold.
  CHECK(footContactLoss(raw, x, drift.detach()).item<double>() == 0.0);
}

TEST_CASE("ae: foot_weight adds the foot-contact term to the loss, 0 leaves it out", "[ae]") {
  ModelConfig c = test::tinyConfig();
  FeatureStats identity;  // raw features in, raw features out
  identity.std.fill(1.0f);
  torch::manual_seed(0);
  MotionAe plain(c.ae, identity);
  c.ae.foot_weight = 2.0;
  torch::manual_seed(0);
  MotionAe footed(c.ae, identity);
  const torch::Tensor x =
      dogWalkFeatures().index({torch::indexing::Slice(), torch::indexing::Slice(0, 32)});
  const AeOutput a = plain->forward(x), b = footed->forward(x);
  CHECK(a.foot.item<double>() == 0.0);
  // An untrained AE's paws do not stand still where the walk's do.
  CHECK(b.foot.item<double>() > 0.0);
  CHECK(b.loss.item<double>() ==
        Approx(a.loss.item<double>() + 2.0 * b.foot.item<double>()).epsilon(1e-5));
}
