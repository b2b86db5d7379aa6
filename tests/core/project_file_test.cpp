#include "core/project_file.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/species_table.h"
#include "core/utf8_text.h"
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

TEST_CASE("project file: a truncated file's error quotes 60 bytes of what it read, not 10 KB",
          "[project]") {
  const fs::path dir = freshDir("truncated");
  const fs::path path = dir / "p.json";
  // Cut inside takes[0]'s base64: the parser's "last read" is the whole string up to the cut.
  const std::string text = projectToJson(sampleProject()).dump(1);
  const size_t data = text.find("\"data\": \"");
  REQUIRE(data != std::string::npos);
  writeFileAtomically(path, text.substr(0, data + 10000));
  const std::string error = loadError(path);
  INFO(error);
  CHECK_THAT(error, Catch::StartsWith(path.string() + ": not a project file (JSON: "));
  CHECK_THAT(error, Catch::Contains("parse error at line ") &&
                        Catch::Contains("missing closing quote; last read: '\""));
  CHECK_THAT(error, Catch::Contains("...' (9992 bytes, the first 60 shown))"));
  CHECK(error.size() < 400);

  // Cut between UTF-8 characters: a prompt of 3-byte characters keeps whole ones (59 bytes).
  Project p = sampleProject();
  p.draft = ProjectDraft{};
  std::string prompt = "a";
  for (int i = 0; i < 40; ++i) prompt += "\xe6\x97\xa5";  // U+65E5
  p.draft->prompt = prompt;
  const std::string with_prompt = projectToJson(p).dump();
  const size_t at = with_prompt.find(prompt);
  REQUIRE(at != std::string::npos);
  writeFileAtomically(path, with_prompt.substr(0, at + 100));
  const std::string cut = loadError(path);
  INFO(cut);
  CHECK(invalidUtf8Offset(cut) == std::string::npos);
  CHECK_THAT(cut, Catch::Contains("last read: '\"a" + prompt.substr(1, 19 * 3) + "...' (101 " +
                                  "bytes, the first 59 shown)"));
  fs::remove_all(dir);
}

TEST_CASE("project file: a JSON error keeps what was expected and is cut only where it quotes",
          "[project]") {
  const std::string long_text(500, 'A');
  // What was expected stays after the excerpt.
  const std::string expected = shortenQuotedJsonText(
      "[json.exception.parse_error.101] parse error at line 2, column 0: syntax error while "
      "parsing object key - invalid string: control character U+000A (LF) must be escaped to "
      "\\u000A or \\n; last read: '\"" +
      long_text + "<U+000A>'; expected string literal");
  CHECK_THAT(expected, Catch::EndsWith("last read: '\"" + long_text.substr(0, 59) +
                                       "...' (509 bytes, the first 60 shown); expected string "
                                       "literal"));
  CHECK_THAT(shortenQuotedJsonText("parse error - invalid literal; last read: 'tru" + long_text +
                                   "'; expected '[', '{', or a literal"),
             Catch::EndsWith("' (503 bytes, the first 60 shown); expected '[', '{', or a literal"));
  // A number overflow quotes the number.
  CHECK(shortenQuotedJsonText("[json.exception.out_of_range.406] number overflow parsing '1e" +
                              std::string(300, '9') + "'") ==
        "[json.exception.out_of_range.406] number overflow parsing '1e" + std::string(58, '9') +
            "...' (302 bytes, the first 60 shown)");
  // Short quotes and messages that quote nothing are left as they are.
  for (const std::string& same :
       {std::string("parse error at line 1, column 10: syntax error while parsing value - "
                    "invalid literal; last read: '\"a\": truA'"),
        std::string("parse error at line 1, column 6: syntax error while parsing array - "
                    "unexpected end of input; expected ']'")})
    CHECK(shortenQuotedJsonText(same) == same);
  // An ill-formed byte in the quote is left out (the message stays valid UTF-8).
  const std::string bad = shortenQuotedJsonText(
      "invalid string: ill-formed UTF-8 byte; last "
      "read: '\"x\xff'");
  CHECK(bad ==
        "invalid string: ill-formed UTF-8 byte; last read: '\"x...' (3 bytes, the first 2 "
        "shown)");
}

TEST_CASE("project file: a draft's variants above kMaxVariants are refused naming the bound",
          "[project]") {
  const fs::path dir = freshDir("variants");
  const fs::path path = dir / "p.json";
  REQUIRE(kMaxVariants == 64);  // xmogen generate --variants and the script's `variants K`
  Project p = sampleProject();
  p.draft = ProjectDraft{};
  const nlohmann::json good = projectToJson(p);
  const auto withChange = [&](auto change) { return loadErrorOfChanged(good, change, path); };
  // 100000 loaded before, and `generate` then sampled a batch of 100000 for minutes.
  CHECK_THAT(withChange([](auto& j) { j["draft"]["variants"] = 100000; }),
             Catch::Contains(path.string() + ": draft.variants: expected 1 .. 64, got 100000"));
  CHECK_THAT(withChange([](auto& j) { j["draft"]["variants"] = 65; }),
             Catch::Contains("draft.variants: expected 1 .. 64, got 65"));
  CHECK(withChange([](auto& j) { j["draft"]["variants"] = 64; }).empty());
  CHECK(loadProject(path).draft->variants == 64);
  // A save never writes what the loader refuses.
  const std::string before = readFile(path);
  p.draft->variants = 65;
  CHECK_THAT(validateProject(p), Catch::Contains("rule 7: draft: variants 65 is above 64"));
  CHECK_THROWS_WITH(saveProject(path, p),
                    Catch::Contains("not saved") && Catch::Contains("variants 65 is above 64"));
  CHECK(readFile(path) == before);
  fs::remove_all(dir);
}
