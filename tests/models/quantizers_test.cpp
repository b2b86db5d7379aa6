#include "models/quantizers.h"

#include <catch2/catch.hpp>

#include "models/ae_test_helpers.h"
#include "models/ae_test_zoo.h"
#include "models/ae_training.h"

using namespace xmogen;

TEST_CASE("ae bottleneck fsq: every channel takes its level count of values, straight-through",
          "[ae][fsq]") {
  Fsq fsq(std::vector<int>{8, 5, 3});
  torch::manual_seed(0);
  const torch::Tensor z = (4.0 * torch::randn({2, 500, 3})).requires_grad_();
  const BottleneckOutput out = fsq->forward(z);
  const std::vector<int> levels{8, 5, 3};
  for (int c = 0; c < 3; ++c) {
    const torch::Tensor codes = out.codes.select(2, c);
    CHECK(codes.min().item<int64_t>() == 0);
    CHECK(codes.max().item<int64_t>() == levels[c] - 1);
    CHECK(std::get<0>(at::_unique(codes)).numel() == levels[c]);
  }
  CHECK(out.z.abs().max().item<double>() <= 1.0 + 1e-6);
  // Values are (code - floor(L/2)) / floor(L/2).
  CHECK(out.z.select(2, 1)[0][0].item<double>() ==
        Approx((out.codes.select(2, 1)[0][0].item<int64_t>() - 2) / 2.0));
  out.z.sum().backward();
  CHECK(torch::isfinite(z.grad()).all().item<bool>());
  CHECK(z.grad().abs().sum().item<double>() > 0);  // tanh' through the rounding
  CHECK_THROWS_WITH(Fsq(std::vector<int>{8, 1}), Catch::Contains("at least 2 levels"));
}

TEST_CASE("ae bottleneck vq: codebook starts from the data, nearest codes, EMA only in training",
          "[ae][vq]") {
  torch::manual_seed(0);
  VectorQuantizer vq(8, 2);
  // Four tight clusters: after initialisation every cluster has a code near it.
  const torch::Tensor centres =
      torch::tensor({{5.0f, 5.0f}, {-5.0f, 5.0f}, {5.0f, -5.0f}, {-5.0f, -5.0f}});
  const torch::Tensor z =
      (centres.repeat({64, 1}) + 0.05 * torch::randn({256, 2})).view({4, 64, 2});
  vq->train();
  BottleneckOutput out = vq->forward(z);
  for (int i = 0; i < 20; ++i) out = vq->forward(z);
  CHECK((out.z - z).abs().max().item<double>() < 0.5);
  CHECK(out.loss.item<double>() < 0.01);
  const torch::Tensor nearest = vq->nearest(z.view({-1, 2}));
  CHECK(torch::equal(nearest.view({4, 64}), out.codes));
  // Eval mode: a pure lookup, the codebook does not move.
  vq->eval();
  const torch::Tensor before = vq->codebook().clone();
  vq->forward(z + 1.0);
  CHECK(torch::equal(before, vq->codebook()));
  // Straight-through: the gradient reaches z unchanged.
  vq->train();
  const torch::Tensor zg = z.clone().requires_grad_();
  vq->forward(zg).z.sum().backward();
  CHECK(torch::allclose(zg.grad(), torch::ones_like(zg)));
}

TEST_CASE("ae bottleneck rvq: later stages shrink the residual", "[ae][rvq]") {
  torch::manual_seed(0);
  ResidualVq one(1, 16, 4), three(3, 16, 4);
  const torch::Tensor z = torch::randn({8, 32, 4});
  one->train();
  three->train();
  BottleneckOutput a, b;
  for (int i = 0; i < 30; ++i) {
    a = one->forward(z);
    b = three->forward(z);
  }
  CHECK(b.codes.sizes() == torch::IntArrayRef({8, 32, 3}));
  const double err1 = (a.z - z).pow(2).mean().item<double>();
  const double err3 = (b.z - z).pow(2).mean().item<double>();
  INFO("residual MSE 1 stage " << err1 << ", 3 stages " << err3);
  CHECK(err3 < 0.6 * err1);
}

TEST_CASE("ae bottleneck: the AE trains with each of vq, fsq, rvq, its loss falls, reruns repeat",
          "[ae][bottleneck]") {
  const Dataset& zoo = test::aeTestZoo();
  const MotionData train = MotionData::load(zoo, "train", zoo.readStats());
  for (const char* kind : {"vq", "fsq", "rvq"}) {
    const ModelConfig c = test::tinyConfig(kind);
    torch::manual_seed(2);
    MotionAe ae(c.ae, train.stats());
    CHECK(ae->bottleneck().kind() == kind);
    const TrainHistory h = trainMotionAe(ae, train, c.train, 60, 2);
    // Codebook initialisation and dead-code resets draw from the seeded global generator, so
    // a rerun repeats the history exactly.
    torch::manual_seed(2);
    MotionAe again(c.ae, train.stats());
    CHECK(trainMotionAe(again, train, c.train, 60, 2).loss == h.loss);
    INFO(kind << ": loss " << test::headMean(h.loss, 5) << " -> " << test::tailMean(h.loss, 5));
    CHECK(test::tailMean(h.loss, 5) < 0.5 * test::headMean(h.loss, 5));
    torch::NoGradGuard no_grad;
    const AeOutput out = ae->forward(train.wholeClip(0).features);
    CHECK(out.codes.defined());
  }
}
