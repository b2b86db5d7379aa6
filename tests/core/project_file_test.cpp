#include "core/project_file.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/species_table.h"
#include "test_paths.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

fs::path freshDir(const std::string& name) {
  const fs::path d = test::freshTempPath("project_test_" + name);
  fs::create_directories(d);
  return d;
}

std::shared_ptr<const MotionClip> motionOf(int frames, float scale) {
  auto clip = std::make_shared<MotionClip>(frames);
  for (size_t i = 0; i < clip->xyz.size(); ++i)
    clip->xyz[i] = scale * std::sin(0.37f * float(i)) + 1e-7f * float(i);
  return clip;
}

Project sampleProject() {
  Project p;
  Take a;
  a.name = "tiger walk";
  a.prompt = "a tiger walks forward then turns left";
  a.species = "tiger";
  a.seed = 18446744073709551557ull;  // seeds are full 64-bit
  a.guidance = 3.0;
  a.steps = 10;
  a.motion = motionOf(80, 1.5f);
  const int ia = p.add(a);
  Take b = a;
  b.name = "tiger walk, jump";
  b.origin = TakeOrigin::kEdited;
  b.sources = {ia};
  b.prompt = "a tiger jumps";
  b.status = TakeStatus::kAccepted;
  b.track = 1;
  b.start_frame = 12;
  b.motion = motionOf(64, -0.8f);
  const int ib = p.add(b);
  p.selected_take = ib;
  p.mask = Mask{ib, 10, 40};
  return p;
}

void checkSame(const Project& a, const Project& b) {
  REQUIRE(a.takes.size() == b.takes.size());
  CHECK(a.next_take_id == b.next_take_id);
  CHECK(a.selected_take == b.selected_take);
  REQUIRE(a.mask.has_value() == b.mask.has_value());
  if (a.mask)
    CHECK((a.mask->take == b.mask->take && a.mask->begin == b.mask->begin &&
           a.mask->end == b.mask->end));
  for (size_t i = 0; i < a.takes.size(); ++i) {
    const Take &x = a.takes[i], &y = b.takes[i];
    CHECK(x.id == y.id);
    CHECK(x.name == y.name);
    CHECK(x.origin == y.origin);
    CHECK(x.sources == y.sources);
    CHECK(x.prompt == y.prompt);
    CHECK(x.species == y.species);
    CHECK(x.seed == y.seed);
    CHECK(x.guidance == y.guidance);
    CHECK(x.steps == y.steps);
    CHECK(x.status == y.status);
    CHECK(x.track == y.track);
    CHECK(x.start_frame == y.start_frame);
    REQUIRE(x.frames() == y.frames());
    CHECK(x.motion->xyz == y.motion->xyz);  // bit-exact floats
  }
}

BoneLengths builtinSpeciesBonesForTest() { return builtinSpecies().find("giraffe")->bones; }

std::string loadError(const fs::path& path) {
  try {
    loadProject(path);
  } catch (const ProjectFileError& e) {
    return e.what();
  }
  return "";
}

// The load error of `good` edited by `change`, written to `path` ("" when it loads).
template <typename Change>
std::string loadErrorOfChanged(nlohmann::json j, Change change, const fs::path& path) {
  change(j);
  writeFileAtomically(path, j.dump());
  return loadError(path);
}

}  // namespace

TEST_CASE("project file: save and load give back the same project, floats bit-exact", "[project]") {
  const fs::path dir = freshDir("roundtrip");
  const Project p = sampleProject();
  REQUIRE(validateProject(p).empty());
  saveProject(dir / "a.xmogen.json", p);
  checkSame(p, loadProject(dir / "a.xmogen.json"));
  // An empty project round-trips too.
  saveProject(dir / "empty.json", Project{});
  CHECK(loadProject(dir / "empty.json").takes.empty());
  fs::remove_all(dir);
}

TEST_CASE("project file: a corrupt or invalid file is refused naming the file and the field",
          "[project]") {
  const fs::path dir = freshDir("corrupt");
  const fs::path path = dir / "p.json";
  const nlohmann::json good = projectToJson(sampleProject());
  const auto withChange = [&](auto change) { return loadErrorOfChanged(good, change, path); };
  writeFileAtomically(path, good.dump().substr(0, 300));  // truncated
  CHECK_THAT(loadError(path), Catch::Contains(path.string()) && Catch::Contains("not a project"));
  CHECK_THAT(withChange([](auto& j) { j["format"] = "something"; }),
             Catch::Contains("format") && Catch::Contains("xmogen-project"));
  CHECK_THAT(withChange([](auto& j) { j["version"] = 2; }), Catch::Contains("version"));
  CHECK_THAT(withChange([](auto& j) { j["takes"][1].erase("species"); }),
             Catch::Contains("takes[1].species: missing"));
  CHECK_THAT(withChange([](auto& j) { j["takes"][0]["status"] = "maybe"; }),
             Catch::Contains("takes[0].status"));
  CHECK_THAT(withChange([](auto& j) { j["takes"][0]["motion"]["data"] = "Zm9v!mFy"; }),
             Catch::Contains("takes[0].motion.data"));
  CHECK_THAT(withChange([](auto& j) { j["takes"][0]["motion"]["frames"] = 81; }),
             Catch::Contains("takes[0].motion.data: expected 24300 bytes"));
  // Valid JSON whose project breaks a rule.
  CHECK_THAT(withChange([](auto& j) { j["takes"][1]["id"] = 1; }), Catch::Contains("rule 1"));
  CHECK_THAT(withChange([](auto& j) { j["takes"][1]["sources"] = {9}; }),
             Catch::Contains("rule 3"));
  CHECK_THAT(withChange([](auto& j) { j["mask"]["end"] = 65; }), Catch::Contains("rule 6"));
  CHECK_THAT(withChange([](auto& j) { j["selected_take"] = 7; }), Catch::Contains("rule 5"));
  CHECK_THAT(withChange([](auto& j) { j["next_take_id"] = 2; }), Catch::Contains("rule 1"));
  CHECK_THAT(withChange([](auto& j) { j["takes"][1]["sources"] = {2}; }),
             Catch::Contains("rule 3"));  // a take cannot be its own source
  CHECK_THAT(withChange([](auto& j) { j["takes"][1]["sources"] = {4294967297ll}; }),
             Catch::Contains("takes[1].sources"));  // would wrap to take 1 as an int
  // A damaged frame count is refused before anything that size is allocated.
  CHECK_THAT(withChange([](auto& j) { j["takes"][0]["motion"]["frames"] = 2000000000; }),
             Catch::Contains("takes[0].motion.data: expected"));
  // Non-finite joint positions (a NaN written as float32 bits) are refused, not loaded.
  {
    Project bad = sampleProject();
    auto clip = std::make_shared<MotionClip>(*bad.takes[0].motion);
    clip->xyz[5] = std::nanf("");
    bad.takes[0].motion = clip;
    nlohmann::json j = projectToJson(bad);
    writeFileAtomically(path, j.dump());
    CHECK_THAT(loadError(path), Catch::Contains("rule 2") && Catch::Contains("finite"));
  }
  CHECK_THROWS_WITH(loadProject(dir / "missing.json"), Catch::Contains("missing.json"));
  // A number beyond double's range is refused as a bad file naming it, not a bare JSON error.
  {
    std::string text = good.dump();
    const size_t at = text.find("\"guidance\":");
    REQUIRE(at != std::string::npos);
    text.replace(at, text.find_first_of(",}", at) - at, "\"guidance\":1e400");
    writeFileAtomically(path, text);
    CHECK_THAT(loadError(path), Catch::Contains(path.string()) && Catch::Contains("not a project"));
  }
  // Above int64 the message gives the number the file holds, not its wrapped value.
  CHECK_THAT(withChange([](auto& j) { j["next_take_id"] = 18446744073709551615ull; }),
             Catch::Contains("next_take_id") && Catch::Contains("got 18446744073709551615"));
  fs::remove_all(dir);
}

TEST_CASE("project file: take ids stop at kMaxTakeId: above it a file is refused, add() refuses",
          "[project]") {
  const fs::path dir = freshDir("take_ids");
  const fs::path path = dir / "p.json";
  const nlohmann::json good = projectToJson(sampleProject());
  const auto withChange = [&](auto change) { return loadErrorOfChanged(good, change, path); };
  REQUIRE(kMaxTakeId == 1000000000);
  // INT_MAX loaded before, and the next take's next_take_id++ overflowed: every save after it
  // failed "rule 1: next_take_id must be >= 1".
  CHECK_THAT(
      withChange([](auto& j) { j["next_take_id"] = 2147483647; }),
      Catch::Contains(path.string() + ": next_take_id: expected 1 .. 1000000000, got 2147483647"));
  CHECK_THAT(withChange([](auto& j) { j["next_take_id"] = 1000000001; }),
             Catch::Contains("next_take_id: expected 1 .. 1000000000, got 1000000001"));
  CHECK_THAT(
      withChange([](auto& j) {
        j["takes"][1]["id"] = 2000000000;
        j["next_take_id"] = 3;
      }),
      Catch::Contains(path.string() + ": takes[1].id: expected 1 .. 1000000000, got 2000000000"));
  CHECK_THAT(withChange([](auto& j) { j["selected_take"] = 2147483647; }),
             Catch::Contains("selected_take: expected 0 .. 1000000000"));

  // At the bound a project loads and saves, and refuses another take, unchanged.
  REQUIRE(withChange([](auto& j) { j["next_take_id"] = kMaxTakeId; }).empty());
  Project full = loadProject(path);
  CHECK(full.next_take_id == kMaxTakeId);
  const Take more = full.takes[0];
  CHECK_THROWS_AS(full.add(more), std::length_error);
  CHECK_THROWS_WITH(full.add(more), Catch::Contains("every take id"));
  CHECK(full.next_take_id == kMaxTakeId);
  CHECK(full.takes.size() == 2);
  saveProject(path, full);
  CHECK(loadProject(path).next_take_id == kMaxTakeId);
  // One below it, the last id is given out and the project is still valid.
  full.next_take_id = kMaxTakeId - 1;
  CHECK(full.add(more) == kMaxTakeId - 1);
  CHECK(full.next_take_id == kMaxTakeId);
  CHECK(validateProject(full).empty());

  // validateProject refuses what the loader refuses, so no save writes such a file.
  Project over = sampleProject();
  over.next_take_id = kMaxTakeId + 1;
  CHECK_THAT(validateProject(over),
             Catch::Contains("rule 1: next_take_id 1000000001 must be 1 .. 1000000000"));
  const std::string before = readFile(path);
  CHECK_THROWS_WITH(saveProject(path, over), Catch::Contains("not saved"));
  CHECK(readFile(path) == before);
  fs::remove_all(dir);
}

TEST_CASE("project file: text that is not UTF-8 is not saved, naming the take and the field",
          "[project]") {
  const fs::path dir = freshDir("utf8");
  const fs::path path = dir / "p.json";
  saveProject(path, sampleProject());
  const std::string before = readFile(path);
  Project bad = sampleProject();
  bad.takes[0].name = "a person walks forward to t\xc3";  // a character cut in half
  CHECK_THROWS_WITH(saveProject(path, bad),
                    Catch::Contains(path.string()) && Catch::Contains("rule 8") &&
                        Catch::Contains("take 1: name") && Catch::Contains("byte 27"));
  Project draft = sampleProject();
  draft.draft = ProjectDraft{};
  draft.draft->prompt = "\xff";
  CHECK_THROWS_WITH(saveProject(path, draft), Catch::Contains("draft.prompt"));
  CHECK(readFile(path) == before);
  // Accents, CJK and emoji are text like any other.
  Project fine = sampleProject();
  fine.takes[0].name = "t\xc3\xa9 \xe6\x97\xa5 \xf0\x9f\x90\x85";
  saveProject(path, fine);
  CHECK(loadProject(path).takes[0].name == fine.takes[0].name);
  fs::remove_all(dir);
}

TEST_CASE("project file: an invalid project is not saved and the old file is kept", "[project]") {
  const fs::path dir = freshDir("keep");
  const fs::path path = dir / "p.json";
  saveProject(path, sampleProject());
  const std::string before = readFile(path);
  Project bad = sampleProject();
  bad.mask = Mask{bad.takes[0].id, 30, 20};
  CHECK_THROWS_WITH(saveProject(path, bad),
                    Catch::Contains("not saved") && Catch::Contains("rule 6"));
  CHECK(readFile(path) == before);
  // Whatever save accepts, load accepts: the loader's limits are rules that save checks.
  Project odd = sampleProject();
  odd.takes[1].track = 1500000000;
  saveProject(dir / "odd.json", odd);
  CHECK(loadProject(dir / "odd.json").takes[1].track == 1500000000);
  fs::remove(dir / "odd.json");
  for (int change = 0; change < 4; ++change) {
    Project q = sampleProject();
    if (change == 0) q.next_take_id = 0, q.takes.clear(), q.mask.reset(), q.selected_take = 0;
    if (change == 1) q.takes[0].steps = -1;
    if (change == 2) q.takes[0].guidance = std::nan("");
    if (change == 3) q.takes[0].start_frame = -3;
    INFO("change " << change);
    CHECK_THROWS_WITH(saveProject(path, q), Catch::Contains("not saved"));
  }
  CHECK(readFile(path) == before);
  // No temporary file left beside it.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  CHECK(files == 1);
  fs::remove_all(dir);
}

TEST_CASE("project file: the panels' draft round-trips exactly, a file without one loads with none",
          "[project]") {
  const fs::path dir = freshDir("draft");
  Project p = sampleProject();
  ProjectDraft d;
  d.prompt = "an okapi walks forward\nthen stops";
  d.species = "okapi";
  d.frames = 0;  // the length estimator's
  d.seed = 18446744073709551557ull;
  d.guidance = 2.5;
  d.final_quality = true;
  d.variants = 3;
  BoneLengths rig{};
  for (int i = 0; i < kNumBones; ++i) rig[i] = 0.1 + 0.013 * i + 1e-9 * i;
  d.bones = rig;
  d.bones_source = "take 2's bones";
  d.invent_name = "okapi";
  d.preview_species = "okapi";
  rig[kNeck - 1] *= 1.37;
  d.preview_bones = rig;
  p.draft = d;
  saveProject(dir / "p.json", p);
  const Project back = loadProject(dir / "p.json");
  checkSame(p, back);
  REQUIRE(back.draft.has_value());
  CHECK(*back.draft == d);  // every field, the bones bit for bit
  CHECK(back.draft->preview_bones != back.draft->bones);

  // A default draft (nothing typed yet) round-trips too, with no bones and no preview.
  p.draft = ProjectDraft{};
  saveProject(dir / "p.json", p);
  CHECK(*loadProject(dir / "p.json").draft == ProjectDraft{});

  // Files written before drafts existed have no "draft" field: they load, with none.
  nlohmann::json old = projectToJson(sampleProject());
  REQUIRE_FALSE(old.contains("draft"));
  writeFileAtomically(dir / "old.json", old.dump());
  CHECK_FALSE(loadProject(dir / "old.json").draft.has_value());
  fs::remove_all(dir);
}

TEST_CASE("project file: a broken draft is refused naming the field, an invalid one is not saved",
          "[project]") {
  const fs::path dir = freshDir("draft_bad");
  const fs::path path = dir / "p.json";
  Project p = sampleProject();
  p.draft = ProjectDraft{};
  p.draft->preview_species = "okapi";
  p.draft->preview_bones = builtinSpeciesBonesForTest();
  const nlohmann::json good = projectToJson(p);
  const auto withChange = [&](auto change) { return loadErrorOfChanged(good, change, path); };
  CHECK(withChange([](auto&) {}).empty());
  CHECK_THAT(withChange([](auto& j) { j["draft"]["quality"] = "best"; }),
             Catch::Contains(path.string() + ": draft.quality: expected draft or final"));
  CHECK_THAT(withChange([](auto& j) { j["draft"].erase("prompt"); }),
             Catch::Contains("draft.prompt: missing"));
  CHECK_THAT(withChange([](auto& j) { j["draft"]["variants"] = 0; }),
             Catch::Contains("draft.variants: expected 1 .."));
  CHECK_THAT(withChange([](auto& j) {
               j["draft"]["bones"] = {1, 2};
             }),
             Catch::Contains("draft.bones: expected null or an array of 24"));
  CHECK_THAT(withChange([](auto& j) { j["draft"]["preview"]["bones"][6] = "long"; }),
             Catch::Contains("draft.preview.bones: element 6 is \"long\""));
  CHECK_THAT(withChange([](auto& j) { j["draft"]["preview"]["bones"][6] = -0.1; }),
             Catch::Contains("rule 7: draft.preview_bones[6] (left_ankle) is -0.1; expected > 0"));
  CHECK_THAT(withChange([](auto& j) { j["draft"]["preview"]["bones"] = nullptr; }),
             Catch::Contains("draft.preview.bones: expected an array"));

  // Saving refuses what loading would, and keeps the file there.
  saveProject(path, p);
  const std::string before = readFile(path);
  Project bad = p;
  bad.draft->bones = BoneLengths{};  // all 0: no skeleton
  CHECK_THROWS_WITH(saveProject(path, bad),
                    Catch::Contains("not saved") && Catch::Contains("rule 7: draft.bones[0]"));
  bad = p;
  bad.draft->preview_species.clear();
  CHECK_THROWS_WITH(saveProject(path, bad), Catch::Contains("preview_species"));
  CHECK(readFile(path) == before);
  fs::remove_all(dir);
}
