#include "models/motion_data.h"

#include <catch2/catch.hpp>

#include "core/motion_features.h"
#include "models/ae_test_zoo.h"

using namespace xmogen;

TEST_CASE("motion_data: clips load as normalised features with their species' bones",
          "[motion_data]") {
  const Dataset& zoo = test::aeTestZoo();
  const MotionData train = MotionData::load(zoo, "train", zoo.readStats());
  REQUIRE(train.size() == zoo.split("train").size());
  CHECK(train.speciesIds().size() == 6);

  const MotionItem& item = train.item(3);
  MotionFeatures f = encodeFeatures(zoo.readClip(item.id));
  zoo.readStats().normalize(f);
  REQUIRE(item.rows() == f.rows);
  CHECK(item.features[5][40].item<float>() == Approx(f.at(5, 40)).margin(1e-6));
  const BoneLengths& bones = zoo.species().at(item.species).bones;
  CHECK(item.bones[4].item<float>() == Approx(bones[4]).margin(1e-6));
  CHECK(train.speciesIds()[item.species_index] == item.species);
  CHECK_FALSE(item.captions.empty());

  // The train split normalised with its own statistics has zero mean.
  std::vector<torch::Tensor> rows;
  for (size_t i = 0; i < train.size(); ++i) rows.push_back(train.item(i).features);
  CHECK(torch::cat(rows).mean(0).abs().max().item<float>() < 1e-3);
}

TEST_CASE("motion_data: random crops are reproducible for a seed and come from the clips",
          "[motion_data]") {
  const Dataset& zoo = test::aeTestZoo();
  const MotionData train = MotionData::load(zoo, "train", zoo.readStats());
  torch::Generator g1 = makeGenerator(11), g2 = makeGenerator(11), g3 = makeGenerator(12);
  const Batch a = train.sampleBatch(8, 32, g1);
  const Batch b = train.sampleBatch(8, 32, g2);
  const Batch c = train.sampleBatch(8, 32, g3);
  REQUIRE(a.features.sizes() == torch::IntArrayRef({8, 32, kFeatureDim}));
  CHECK(a.features.dtype() == torch::kFloat32);
  CHECK(a.bones.sizes() == torch::IntArrayRef({8, kNumBones}));
  CHECK(torch::equal(a.features, b.features));
  CHECK(a.clips == b.clips);
  CHECK_FALSE(torch::equal(a.features, c.features));
  for (int k = 0; k < a.size(); ++k) {
    const MotionItem& item = train.item(a.clips[k]);
    CHECK(a.starts[k] + 32 <= item.rows());
    CHECK(torch::equal(a.features[k], item.features.narrow(0, a.starts[k], 32)));
    CHECK(torch::equal(a.bones[k], item.bones));
    CHECK(a.captions[k] >= 0);
    CHECK(a.captions[k] < static_cast<int>(item.captions.size()));
  }
  // A second batch from the same generator continues the stream instead of repeating it.
  CHECK_FALSE(torch::equal(train.sampleBatch(8, 32, g1).features, a.features));
}

TEST_CASE("motion_data: refuses bad crop lengths and empty splits", "[motion_data]") {
  const Dataset& zoo = test::aeTestZoo();
  const MotionData val = MotionData::load(zoo, "val", zoo.readStats());
  torch::Generator g = makeGenerator(1);
  CHECK_THROWS_WITH(val.sampleBatch(4, 30, g), Catch::Contains("multiple of 4"));
  CHECK_THROWS_WITH(val.sampleBatch(4, 4000, g), Catch::Contains("at least 4000"));
  CHECK_THROWS_WITH(MotionData::load(zoo, "test_unseen", zoo.readStats()),
                    Catch::Contains("split test_unseen") && Catch::Contains("empty"));
  const Batch whole = val.wholeClip(0);
  CHECK(whole.features.size(1) % 4 == 0);
  CHECK(whole.features.size(1) > val.item(0).rows() - 4);
}
