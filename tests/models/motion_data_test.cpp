#include "models/motion_data.h"

#include <filesystem>

#include <catch2/catch.hpp>

#include "core/dataset_writer.h"
#include "core/motion_features.h"
#include "core/zoo.h"
#include "models/ae_test_zoo.h"
#include "tests/test_paths.h"

using namespace xmogen;
namespace fs = std::filesystem;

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

TEST_CASE("motion_data: a clip on other bones than its species' trains on its own skeleton",
          "[motion_data]") {
  // An imported subject is not the table's typical member: the T-pose token and the MCM target
  // are the bones the clip moves on. A zoo clip (made on the table's bones) keeps the table's.
  const Species& tiger = builtinSpecies().at("tiger");
  const fs::path dir = test::freshTempPath("motion_data_own_bones");
  DatasetWriter w(dir, true);
  for (int k = 0; k < 2; ++k) {
    MotionClip clip = makeZooClip(tiger, 3, static_cast<uint64_t>(k)).motion;
    if (k == 1)
      for (float& v : clip.xyz) v *= 1.2f;  // a bigger tiger: every bone 1.2 x
    const std::string id = "t" + std::to_string(k);
    w.addClip(id, clip, {{"a tiger walks", 0, 0}},
              "{\"id\":\"" + id + "\",\"species\":\"tiger\",\"source\":\"test\",\"frames\":" +
                  std::to_string(clip.frames) + ",\"fps\":20}",
              kTrainSplit);
  }
  w.commit(SpeciesTable({tiger}));
  const Dataset d = Dataset::open(dir);
  const MotionData data = MotionData::load(d, "train", d.readStats());
  REQUIRE(data.size() == 2);
  for (size_t i = 0; i < data.size(); ++i) {
    const MotionItem& item = data.item(i);
    const double scale = item.id == "t1" ? 1.2 : 1.0;
    for (int b = 0; b < kNumBones; ++b) {
      INFO(item.id << " bone " << b);
      CHECK(item.bones[b].item<float>() == Approx(scale * tiger.bones[b]).margin(1e-4));
    }
  }
  // The table's own, bit for bit, for the zoo clip (training of the shipped model unchanged).
  const MotionItem& zoo = data.item(0).id == "t0" ? data.item(0) : data.item(1);
  for (int b = 0; b < kNumBones; ++b)
    CHECK(zoo.bones[b].item<float>() == static_cast<float>(tiger.bones[b]));
  fs::remove_all(dir);
}
