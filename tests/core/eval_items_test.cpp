#include "core/eval_items.h"

#include <filesystem>
#include <set>

#include <catch2/catch.hpp>

#include "core/species_table.h"
#include "core/zoo_dataset.h"
#include "tests/test_paths.h"

using namespace xmogen;

namespace {

// A small zoo once per test binary (synthesis takes about a second).
const Dataset& smallZoo() {
  static const Dataset data = [] {
    const std::filesystem::path dir = test::freshTempPath("eval_items_zoo");
    ZooDatasetOptions o;
    o.out = dir;
    o.clips = 120;
    o.seed = 3;
    writeZooDataset(o, builtinSpecies());
    return Dataset::open(dir);
  }();
  return data;
}

}  // namespace

TEST_CASE("eval items: a fixed subset, a caption and a crop per repeat, lengths in tokens",
          "[eval]") {
  const Dataset& data = smallZoo();
  EvalItemOptions o;
  o.split = "test";
  o.min_frames = 40;
  o.max_frames = 96;
  o.seed = 5;
  const std::vector<std::string>& all = data.split("test");
  REQUIRE(all.size() >= 8);
  CHECK(evalClipIds(data, o) == all);
  o.max_texts = 6;
  const std::vector<std::string> ids = evalClipIds(data, o);
  REQUIRE(ids.size() == 6);
  CHECK(std::set<std::string>(ids.begin(), ids.end()).size() == 6);
  CHECK(evalClipIds(data, o) == ids);  // same seed, same subset
  o.seed = 6;
  CHECK(evalClipIds(data, o) != ids);
  o.seed = 5;

  int skipped = -1;
  const std::vector<EvalItem> a = evalItems(data, ids, 0, o, &skipped);
  CHECK(static_cast<int>(a.size()) + skipped == 6);
  for (const EvalItem& it : a) {
    CHECK(it.frames % 4 == 0);
    CHECK(it.frames >= o.min_frames);
    CHECK(it.frames <= o.max_frames);
    CHECK(it.real.frames == it.frames);
    CHECK_FALSE(it.caption.empty());
    CHECK(it.reference == data.species().at(it.species).bones);
    // The crop is a piece of the clip: its first frame is one of the clip's frames.
    const MotionClip whole = data.readClip(it.clip_id);
    bool found = false;
    for (int t = 0; t + it.frames <= whole.frames && !found; ++t)
      found = whole.joint(t, 0).x == it.real.joint(0, 0).x &&
              whole.joint(t, 0).z == it.real.joint(0, 0).z &&
              whole.joint(t + it.frames - 1, 5).y == it.real.joint(it.frames - 1, 5).y;
    CHECK(found);
  }
  // Same repeat, same items; another repeat draws again (captions or crops differ somewhere).
  const std::vector<EvalItem> again = evalItems(data, ids, 0, o);
  const std::vector<EvalItem> other = evalItems(data, ids, 1, o);
  REQUIRE(again.size() == a.size());
  bool differs = false;
  for (size_t i = 0; i < a.size(); ++i) {
    CHECK(again[i].caption == a[i].caption);
    CHECK(again[i].real.xyz == a[i].real.xyz);
    if (i < other.size())
      differs = differs || other[i].caption != a[i].caption || other[i].real.xyz != a[i].real.xyz;
  }
  CHECK(differs);
}

TEST_CASE("eval items: an empty split and bad limits are refused", "[eval]") {
  const Dataset& data = smallZoo();
  EvalItemOptions o;
  o.split = "no_such_split";
  CHECK_THROWS_WITH(evalClipIds(data, o), Catch::Contains("no_such_split"));
  o.split = "test";
  o.min_frames = 100;
  o.max_frames = 50;
  CHECK_THROWS_AS(evalItems(data, evalClipIds(data, o), 0, o), std::invalid_argument);
  // A minimum no caption reaches: every clip skipped, none returned.
  o.min_frames = 4000;
  o.max_frames = 4000;
  int skipped = 0;
  CHECK(evalItems(data, evalClipIds(data, o), 0, o, &skipped).empty());
  CHECK(skipped == static_cast<int>(data.split("test").size()));
}
