#include "models/mcm.h"

#include <catch2/catch.hpp>

#include "models/ae_test_helpers.h"
#include "models/ae_test_zoo.h"
#include "models/ae_training.h"

using namespace xmogen;

TEST_CASE("mcm: shapes, metres out, refuses latents of the wrong width", "[mcm]") {
  const ModelConfig c = test::tinyConfig();
  torch::manual_seed(0);
  const torch::Tensor mean = torch::full({24}, 0.3), std = torch::full({24}, 0.1);
  Mcm mcm(c.mcm, 16, mean, std);
  const torch::Tensor latents = torch::randn({5, 7, 16});
  const torch::Tensor b = mcm->forward(latents);
  CHECK(b.sizes() == torch::IntArrayRef({5, 24}));
  CHECK(torch::allclose(b, mcm->forwardStandardized(latents) * 0.1 + 0.3, 1e-5, 1e-6));
  CHECK_THROWS_WITH(mcm->forward(torch::randn({5, 7, 15})), Catch::Contains("(B, L, 16)"));
  CHECK(rSquared(mean.repeat({3, 1}) + torch::randn({3, 24}),
                 mean.repeat({3, 1}) + torch::randn({3, 24})) < 0.5);
}

TEST_CASE("mcm: recovers held-out clips' bone lengths from frozen AE latents (R^2 > 0.9)",
          "[mcm]") {
  const Dataset& zoo = test::aeTestZoo();
  const FeatureStats stats = zoo.readStats();
  const MotionData train = MotionData::load(zoo, "train", stats);
  const ModelConfig c = test::tinyConfig();
  torch::manual_seed(3);
  MotionAe ae(c.ae, stats);
  trainMotionAe(ae, train, c.train, c.train.ae_steps, 3);
  const torch::Tensor ae_before = ae->parameters()[0].clone();

  Mcm mcm = makeMcm(c.mcm, ae, train);
  // 300 steps: R^2 is ~0.88 after 60, ~0.97 after 150-300, ~0.99 after 600.
  const TrainHistory h = trainMcm(mcm, ae, train, c.train, 300, 3);
  CHECK(test::tailMean(h.loss, 5) < 0.5 * test::headMean(h.loss, 5));
  CHECK(torch::equal(ae_before, ae->parameters()[0]));  // the AE stayed frozen

  std::vector<torch::Tensor> predicted, target;
  for (const char* split : {"val", "test"}) {
    const auto [p, t] = predictBones(mcm, ae, MotionData::load(zoo, split, stats));
    predicted.push_back(p);
    target.push_back(t);
  }
  const torch::Tensor p = torch::cat(predicted), t = torch::cat(target);
  const double r2 = rSquared(p, t);
  INFO("MCM R^2 on " << t.size(0) << " held-out clips: " << r2 << "; loss " << h.loss.front()
                     << " -> " << h.loss.back() << "; mean abs error "
                     << (p - t).abs().mean().item<double>() << " m");
  CHECK(r2 > 0.9);
}
