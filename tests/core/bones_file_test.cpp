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

TEST_CASE("bones file: every species of the table is a skeleton; broken bones are named",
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
    "bones file: {\"bones\": [...]} and tpose's samples read back; bad files name the "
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
