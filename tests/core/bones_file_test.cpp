// core/bones_file.h: a skeleton read from a file ({"bones": [...]} or `xmogen tpose`'s JSON) and
// the rules a skeleton keeps (species.json's: body bones > 0, a tail whole or absent).
#include <cmath>
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/bones_file.h"
#include "core/species_table.h"
#include "test_paths.h"

namespace fs = std::filesystem;
using namespace xmogen;
using Catch::Matchers::Contains;

namespace {

BoneLengths tigerBones() { return builtinSpecies().find("tiger")->bones; }

std::string problemWith(int bone, double length) {
  BoneLengths b = tigerBones();
  b[bone] = length;
  return skeletonBonesProblem(b);
}

}  // namespace

TEST_CASE("bones file: every species of the table is a skeleton, broken bones are named",
          "[bones]") {
  for (const Species& s : builtinSpecies().all()) {
    INFO(s.id);
    CHECK(skeletonBonesProblem(s.bones).empty());
  }
  CHECK_THAT(problemWith(kLeftAnkle - 1, -0.1), Contains("bones[6] (left_ankle) is -0.1"));
  CHECK_THAT(problemWith(kNeck - 1, 0), Contains("bones[11] (neck) is 0; expected > 0"));
  CHECK_THAT(problemWith(kHead - 1, INFINITY), Contains("expected a finite length"));
  CHECK_THAT(problemWith(kTail2 - 1, 0), Contains("partly 0"));
  CHECK_THAT(problemWith(kTail2 - 1, -1), Contains("bones[22] (tail2) is -1; expected >= 0"));
  BoneLengths no_tail = tigerBones();
  for (int j = kTail1; j <= kTail3; ++j) no_tail[j - 1] = 0;
  CHECK(skeletonBonesProblem(no_tail).empty());
}

TEST_CASE(
    "bones file: {\"bones\": [...]} and tpose's samples read back, bad files name the "
    "field",
    "[bones]") {
  const fs::path dir = test::freshTempPath("bones_file");
  fs::create_directories(dir);
  const BoneLengths tiger = tigerBones();
  const std::vector<double> values(tiger.begin(), tiger.end());
  writeFileAtomically(dir / "plain.json", nlohmann::json{{"bones", values}}.dump());
  CHECK(readBonesFile(dir / "plain.json") == tiger);
  std::vector<double> second = values;
  second[0] *= 2;
  const nlohmann::json tpose = {
      {"species", "tiger"},
      {"units", "metres"},
      {"samples", {{{"z", {0.0}}, {"bones", values}}, {{"z", {1.0}}, {"bones", second}}}}};
  writeFileAtomically(dir / "tpose.json", tpose.dump());
  CHECK(readBonesFile(dir / "tpose.json") == tiger);  // the first sample, the typical member

  const auto fails = [&](const std::string& name, const std::string& text) -> std::string {
    if (!text.empty()) writeFileAtomically(dir / name, text);
    try {
      readBonesFile(dir / name);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  };
  const std::string where = (dir / "x.json").string();
  CHECK_THAT(fails("x.json", "[1, 2]"), Contains(where + ": expected a JSON object"));
  CHECK_THAT(fails("x.json", R"({"bones": 3})"), Contains("got number"));
  CHECK_THAT(fails("x.json", R"({"samples": []})"), Contains("field 'samples' must be"));
  std::vector<double> bad = values;
  bad[kNeck - 1] = -1;
  CHECK_THAT(fails("x.json", nlohmann::json{{"samples", {{{"bones", bad}}}}}.dump()),
             Contains("field 'samples[0].bones': bones[11] (neck) is -1"));
  CHECK_THAT(fails("absent.json", ""), Contains("absent.json: cannot open"));
  fs::remove_all(dir);
}

TEST_CASE(
    "bones file: writeBonesFile reads back exactly, with its species, a wrong bone order "
    "or bad bones are refused",
    "[bones]") {
  const fs::path dir = test::freshTempPath("bones_file_write");
  fs::create_directories(dir);
  BoneLengths okapi = builtinSpecies().find("giraffe")->bones;
  okapi[kNeck - 1] *= 0.37;  // an edited rig: lengths no species has
  writeBonesFile(dir / "okapi.bones.json", "okapi", okapi);
  const SkeletonFile back = readSkeletonFile(dir / "okapi.bones.json");
  CHECK(back.bones == okapi);  // bit for bit: JSON doubles round-trip
  CHECK(back.species == "okapi");
  CHECK(readBonesFile(dir / "okapi.bones.json") == okapi);

  // The file names its bones in order; another order is refused by name, not silently misread.
  nlohmann::json j = nlohmann::json::parse(readFile(dir / "okapi.bones.json"));
  REQUIRE(j["bone_order"].size() == static_cast<size_t>(kNumBones));
  CHECK(j["bone_order"][0] == "pelvis->left_hip");
  std::swap(j["bone_order"][3], j["bone_order"][4]);
  writeFileAtomically(dir / "swapped.json", j.dump());
  const auto error = [](const fs::path& path) -> std::string {
    try {
      readSkeletonFile(path);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  };
  CHECK_THAT(error(dir / "swapped.json"),
             Contains("field 'bone_order[3]' is \"right_hip->right_knee\"") &&
                 Contains("expected \"left_hip->left_knee\""));
  writeFileAtomically(dir / "species.json", R"({"species": 3, "bones": []})");
  CHECK_THAT(error(dir / "species.json"), Contains("field 'species' is 3; expected a string"));

  // Bad bones are not written, and the file already there stays as it was.
  const std::string before = readFile(dir / "okapi.bones.json");
  BoneLengths bad = okapi;
  bad[kLeftAnkle - 1] = NAN;
  try {
    writeBonesFile(dir / "okapi.bones.json", "okapi", bad);
    FAIL("NaN bones were written");
  } catch (const std::runtime_error& e) {
    CHECK_THAT(e.what(), Contains("okapi.bones.json: not written: bones[6] (left_ankle)"));
  }
  CHECK(readFile(dir / "okapi.bones.json") == before);
  fs::remove_all(dir);
}
