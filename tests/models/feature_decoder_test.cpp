#include "models/feature_decoder.h"

#include <catch2/catch.hpp>

#include "core/motion_features.h"
#include "models/ae_test_zoo.h"
#include "models/motion_data.h"

using namespace xmogen;

namespace {

torch::Tensor clipTensor(const MotionClip& clip) {
  return torch::from_blob(const_cast<float*>(clip.xyz.data()), {clip.frames, kNumJoints, 3},
                          torch::kFloat32)
      .clone();
}

}  // namespace

TEST_CASE("feature decoder: world positions equal core decodeFeatures within 0.1 mm", "[feature]") {
  const Dataset& zoo = test::aeTestZoo();
  const FeatureStats stats = zoo.readStats();
  const MotionData val = MotionData::load(zoo, "val", stats);
  const FeatureDecoder decoder(stats);
  double worst = 0;
  for (size_t i = 0; i < std::min<size_t>(val.size(), 6); ++i) {
    const MotionClip clip = zoo.readClip(val.item(i).id);
    const RootStart start = rootStartOf(clip);
    // Normalised features straight from core; the decoder must undo the normalisation too.
    MotionFeatures f = encodeFeatures(clip);
    const MotionClip expected = decodeFeatures(f, start);
    const torch::Tensor s = torch::tensor({start.x, start.z, start.heading_rad}).view({1, 3});
    const torch::Tensor got = decoder.positions(val.item(i).features.unsqueeze(0), s);
    REQUIRE(got.sizes() == torch::IntArrayRef({1, f.rows, kNumJoints, 3}));
    const double err = (got[0] - clipTensor(expected)).abs().max().item<double>();
    worst = std::max(worst, err);
    // And decoding reproduces the clip itself (frames 1..T-1).
    const double to_clip =
        (got[0] - clipTensor(clip).narrow(0, 1, f.rows)).abs().max().item<double>();
    CHECK(to_clip < 1e-3);
  }
  INFO("worst difference to core decodeFeatures: " << worst << " m");
  CHECK(worst < 1e-4);
}

TEST_CASE("feature decoder: bone lengths equal boneLengthsOf, gradients are finite", "[feature]") {
  const Dataset& zoo = test::aeTestZoo();
  const FeatureStats stats = zoo.readStats();
  const MotionData train = MotionData::load(zoo, "train", stats);
  const FeatureDecoder decoder(stats);
  torch::Generator g = makeGenerator(3);
  const Batch batch = train.sampleBatch(4, 16, g);

  // Local (facing-frame) and world decodings give the same bones: rigid per frame.
  const torch::Tensor world = boneLengths(decoder.positions(batch.features));
  const torch::Tensor local = featureBoneLengths(decoder, batch.features);
  REQUIRE(world.sizes() == torch::IntArrayRef({4, 16, kNumBones}));
  CHECK((world - local).abs().max().item<double>() < 1e-5);
  // The zoo's skeletons are exact: every frame has the species' bones.
  CHECK((local - batch.bones.unsqueeze(1)).abs().max().item<double>() < 1e-3);

  // Per-frame B(x) of core agrees.
  const MotionClip clip = zoo.readClip(train.item(0).id);
  const BoneLengths b = boneLengthsOf(clip.frame(5).data());
  const torch::Tensor t = boneLengths(clipTensor(clip)[5]);
  for (int j = 0; j < kNumBones; ++j) CHECK(t[j].item<double>() == Approx(b[j]).margin(1e-5));

  // Gradients through the whole decoder (including zero-length tail bones of the humans).
  torch::manual_seed(0);
  torch::Tensor x = (batch.features + 0.1 * torch::randn_like(batch.features)).requires_grad_();
  const torch::Tensor objective =
      boneLengths(decoder.positions(x)).sum() + decoder.positions(x).select(3, 0).sum();
  objective.backward();
  REQUIRE(x.grad().defined());
  CHECK(torch::isfinite(x.grad()).all().item<bool>());
  CHECK(x.grad().abs().sum().item<double>() > 0);
  // The yaw and root velocity of row 0 move every later frame.
  CHECK(x.grad().select(2, kRootYawFeature).abs().sum().item<double>() > 0);
  CHECK(x.grad().select(2, kRootVelocityFeature).abs().sum().item<double>() > 0);
}

TEST_CASE("feature decoder: refuses features of the wrong shape", "[feature]") {
  const FeatureDecoder decoder{FeatureStats{}};
  CHECK_THROWS_WITH(decoder.positions(torch::zeros({2, 8, 75})), Catch::Contains("(B, T, 76)"));
  CHECK_THROWS_WITH(decoder.positions(torch::zeros({2, 8, 76}), torch::zeros({2, 2})),
                    Catch::Contains("start of shape (B, 3)"));
  CHECK_THROWS_WITH(boneLengths(torch::zeros({4, 24, 3})), Catch::Contains("(..., 25, 3)"));
}
