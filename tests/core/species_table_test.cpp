#include "core/species_table.h"

#include <filesystem>
#include <fstream>
#include <functional>
#include <set>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/species_builder.h"
#include "test_paths.h"

using namespace xmogen;

namespace {

std::filesystem::path tempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("xmogen_species_test_" + name);
}

// Writes the shipped table with one field changed and returns the load error message.
std::string loadErrorAfter(const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json doc = nlohmann::json::parse(readFile(resourceDir() / "species.json"));
  edit(doc);
  const auto path = tempPath("edited.json");
  writeFileAtomically(path, doc.dump());
  try {
    SpeciesTable::load(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("shipped species table: 40+ species across families, human builds included",
          "[species]") {
  const SpeciesTable& t = builtinSpecies();
  REQUIRE(t.size() >= 40);
  std::set<std::string> families;
  for (const Species& s : t.all()) families.insert(s.family);
  for (const char* f : {"human", "felid", "canid", "equid", "bovid", "cervid", "ursid",
                        "elephantid", "giraffid", "rodent"})
    CHECK(families.count(f) == 1);
  for (const char* id : {"human_adult_man", "human_child_8y", "human_tall_adult",
                         "human_heavy_adult", "tiger", "okapi", "african_bush_elephant"})
    CHECK(t.find(id) != nullptr);
  // Proportions are plausible: each leg is long enough to stand at the measured hip and
  // withers height (the zoo poses legs by IK to those heights) and not absurdly longer; crouched
  // small mammals (cats, rabbits, rats) have legs up to ~2x their standing hip height.
  for (const Species& s : t.all()) {
    const auto& b = s.bones;
    // A human foot bone runs forward to the ball of the foot; a quadruped's metatarsus stands.
    const double foot_drop = s.plan == BodyPlan::kBiped ? 0.45 : 1.0;
    const double hind = b[kLeftKnee - 1] + b[kLeftAnkle - 1] + b[kLeftFoot - 1] * foot_drop;
    INFO(s.id << " hind leg reach " << hind << " m, measured hip height " << s.hip_height_m);
    CHECK(hind >= 0.9 * s.hip_height_m);
    CHECK(hind <= 2.1 * s.hip_height_m);
    if (s.plan == BodyPlan::kQuadruped) {
      const double fore =
          b[kLeftCollar - 1] + b[kLeftShoulder - 1] + b[kLeftElbow - 1] + b[kLeftWrist - 1];
      INFO(s.id << " fore leg reach " << fore << " m, measured withers " << s.shoulder_height_m);
      CHECK(fore >= 0.95 * s.shoulder_height_m);
      CHECK(fore <= 1.9 * s.shoulder_height_m);
    }
    CHECK(s.gait.walk_speed_mps < s.gait.top_speed_mps);
  }
  CHECK_FALSE(t.at("african_bush_elephant").gait.can_jump);
  CHECK_FALSE(t.at("african_bush_elephant").hasGait("trot"));
  CHECK(t.at("dog_labrador").hasGait("gallop"));
}

TEST_CASE("shipped species.json is exactly what the measurements CSV builds", "[species]") {
  const auto csv = test::sharedPath("species/measurements.csv");
  if (csv.empty()) return;
  const SpeciesTable rebuilt(buildSpeciesFromCsv(csv));
  const auto path = tempPath("rebuilt.json");
  rebuilt.save(path);
  CHECK(readFile(path) == readFile(resourceDir() / "species.json"));
}

TEST_CASE("species build: a CSV row the table's rules refuse names its line, nothing is written",
          "[species]") {
  const auto csv = test::sharedPath("species/measurements.csv");
  if (csv.empty()) return;
  const std::string good = readFile(csv);
  const auto edited = tempPath("edited.csv");
  auto buildError = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const size_t at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
    writeFileAtomically(edited, text);
    try {
      buildSpeciesFromCsv(edited);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // Line 2 is the adult man, line 3 the adult woman.
  CHECK_THAT(buildError("\nhuman_adult_man,", "\nRed Fox,"),
             Catch::Contains("edited.csv:2") && Catch::Contains("field 'id'"));
  CHECK_THAT(buildError("\nhuman_adult_woman,", "\nhuman_adult_man,"),
             Catch::Contains("edited.csv:3") && Catch::Contains("appears twice"));
  CHECK_THAT(buildError(",78.0,1.4,2.8,8.0,", ",78.0,9.4,2.8,8.0,"),
             Catch::Contains("edited.csv:2") && Catch::Contains("walk_mps <= trot_mps"));
}

TEST_CASE("species table: save refuses a table load() would refuse and keeps the file",
          "[species]") {
  const auto path = tempPath("kept.json");
  builtinSpecies().save(path);
  const std::string before = readFile(path);
  std::vector<Species> rows = builtinSpecies().all();
  rows[1].gait.walk_speed_mps = rows[1].gait.top_speed_mps * 2;
  CHECK_THROWS_WITH(SpeciesTable(rows).save(path),
                    Catch::Contains("kept.json (not written)") && Catch::Contains("species[1]"));
  rows = builtinSpecies().all();
  rows.push_back(rows[0]);
  CHECK_THROWS_WITH(SpeciesTable(rows).save(path), Catch::Contains("appears twice"));
  CHECK(readFile(path) == before);
}

TEST_CASE("species table: save then load round-trips", "[species]") {
  const auto path = tempPath("roundtrip.json");
  builtinSpecies().save(path);
  const SpeciesTable back = SpeciesTable::load(path);
  REQUIRE(back.size() == builtinSpecies().size());
  for (size_t i = 0; i < back.size(); ++i) {
    const Species& a = back.all()[i];
    const Species& b = builtinSpecies().all()[i];
    CHECK(a.id == b.id);
    for (int k = 0; k < kNumBones; ++k) CHECK(a.bones[k] == Approx(b.bones[k]).margin(1e-6));
    CHECK(a.gait.gaits == b.gait.gaits);
  }
}

TEST_CASE("species table: bad files are refused naming the entry and field", "[species]") {
  using nlohmann::json;
  CHECK_THAT(loadErrorAfter([](json& d) { d["species"][3]["bones_m"][4] = -1; }),
             Catch::Contains("species[3]") && Catch::Contains("bones_m[4]") &&
                 Catch::Contains("right_knee"));
  CHECK_THAT(loadErrorAfter([](json& d) { d["species"][0].erase("body_plan"); }),
             Catch::Contains("missing field 'body_plan'"));
  CHECK_THAT(loadErrorAfter([](json& d) { d["species"][7]["gait"]["gaits"] = {"fly"}; }),
             Catch::Contains("unknown gait \"fly\""));
  CHECK_THAT(loadErrorAfter([](json& d) { d["version"] = 9; }), Catch::Contains("version 9"));
  CHECK_THAT(loadErrorAfter([](json& d) { d["species"][1]["id"] = d["species"][0]["id"]; }),
             Catch::Contains("appears twice"));
  CHECK_THAT(loadErrorAfter([](json& d) { d["species"][6]["has_tail"] = false; }),
             Catch::Contains("tail1") && Catch::Contains("has_tail is false"));
  const auto broken = tempPath("broken.json");
  writeFileAtomically(broken, "{\"format\": ");
  CHECK_THROWS_WITH(SpeciesTable::load(broken), Catch::Contains("not valid JSON"));
}

TEST_CASE("unknown species id suggests near matches", "[species]") {
  CHECK_THROWS_WITH(builtinSpecies().at("tigre"), Catch::Contains("did you mean: tiger"));
}
