// Captions of the procedural zoo: deterministic, 2-3 distinct per clip, varied, and true to the
// plan (turn sides and thresholds, counts, limbs, order of the actions, names of the species).
// Species are built by hand here so these tests do not depend on the species table.
#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "core/csv_reader.h"
#include "core/zoo.h"
#include "test_paths.h"

using namespace xmogen;

namespace {

Species makeSpecies(const std::string& id, const std::string& display, const std::string& family,
                    BodyPlan plan) {
  Species s;
  s.id = id;
  s.display_name = display;
  s.family = family;
  s.plan = plan;
  s.has_tail = plan == BodyPlan::kQuadruped;
  return s;
}

Species man() { return makeSpecies("human_adult_man", "adult man", "human", BodyPlan::kBiped); }
Species woman() {
  return makeSpecies("human_adult_woman", "adult woman", "human", BodyPlan::kBiped);
}
Species tiger() {
  return makeSpecies("tiger", "tiger (Bengal, male)", "felid", BodyPlan::kQuadruped);
}
Species horse() {
  return makeSpecies("horse", "horse (light riding / Thoroughbred)", "equid", BodyPlan::kQuadruped);
}
// Species outside every naming table: their names are the documented fallbacks, which lets
// tests strip the subject and look at the verb phrase alone.
Species genericPerson() { return makeSpecies("test_person", "", "human", BodyPlan::kBiped); }
Species genericBeast() {
  return makeSpecies("test_beast", "tapir", "tapirid", BodyPlan::kQuadruped);
}

ActionSpec act(ActionKind kind, Pace pace = Pace::kNormal, double turn_deg = 0, int repeats = 1,
               Side side = Side::kNone) {
  ActionSpec a;
  a.kind = kind;
  a.pace = pace;
  a.duration_s = 3;
  a.speed_mps = isLocomotion(kind) ? 1.2 : 0;
  a.turn_deg = turn_deg;
  a.repeats = repeats;
  a.side = side;
  return a;
}

std::vector<std::string> captions(const Species& s, const std::vector<ActionSpec>& plan,
                                  uint64_t seed) {
  Rng rng(seed);
  return captionClip(s, plan, rng);
}

std::vector<std::string> words(const std::string& text) {
  std::vector<std::string> out;
  std::string w;
  for (char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '\'') {
      w += c;
    } else if (!w.empty()) {
      out.push_back(w);
      w.clear();
    }
  }
  if (!w.empty()) out.push_back(w);
  return out;
}

bool hasWord(const std::string& text, const std::string& word) {
  const auto ws = words(text);
  return std::find(ws.begin(), ws.end(), word) != ws.end();
}

// Index of the first word starting with one of the stems, or -1.
int firstStem(const std::string& text, const std::vector<std::string>& stems) {
  const auto ws = words(text);
  for (size_t i = 0; i < ws.size(); ++i)
    for (const std::string& s : stems)
      if (ws[i].rfind(s, 0) == 0) return static_cast<int>(i);
  return -1;
}

bool hasAnyWord(const std::string& text, const std::vector<std::string>& any) {
  for (const std::string& w : any)
    if (hasWord(text, w)) return true;
  return false;
}

bool hasStem(const std::string& text, const std::vector<std::string>& stems) {
  return firstStem(text, stems) >= 0;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Rewrites a caption into play order: "S sits after walking" becomes "walking S sits". Every
// other joiner the writer uses ("then", "before", "after that", "after Xing, S ...", "followed
// by") already reads in play order.
std::string chronological(const std::string& c) {
  const size_t at = c.find(" after ");
  if (at == std::string::npos || c.rfind("after ", 0) == 0 || contains(c, "after that")) return c;
  return c.substr(at + 7) + " " + c.substr(0, at);
}

// Subjects the generic species can get (see the fallbacks in core/zoo_caption_names.cpp).
std::string stripSubject(const std::string& c) {
  static const std::vector<std::string> subjects = {"a person ",   "someone ",    "a human ",
                                                    "the person ", "the figure ", "a tapir ",
                                                    "the tapir ",  "the animal ", "the creature "};
  for (const std::string& s : subjects)
    if (c.rfind(s, 0) == 0) return c.substr(s.size());
  return "";
}

bool bipedKind(ActionKind k) {
  switch (k) {
    case ActionKind::kCanter:
    case ActionKind::kRearUp:
    case ActionKind::kGraze:
    case ActionKind::kSniff:
    case ActionKind::kPlayBow:
    case ActionKind::kPounce:
      return false;
    default:
      return true;
  }
}
bool quadrupedKind(ActionKind k) {
  switch (k) {
    case ActionKind::kRun:
    case ActionKind::kSidestep:
    case ActionKind::kSkip:
    case ActionKind::kWave:
    case ActionKind::kKick:
    case ActionKind::kPunch:
    case ActionKind::kCrouch:
    case ActionKind::kDance:
    case ActionKind::kClap:
    case ActionKind::kRaiseArms:
    case ActionKind::kBow:
    case ActionKind::kSquat:
    case ActionKind::kJumpingJacks:
    case ActionKind::kStretch:
      return false;
    default:
      return true;
  }
}

// A random plan drawn by the test itself, covering every field the writer reads.
std::vector<ActionSpec> randomPlan(BodyPlan plan, Rng& rng) {
  std::vector<ActionSpec> out;
  const int n = 1 + rng.below(3);
  while (static_cast<int>(out.size()) < n) {
    const auto k = static_cast<ActionKind>(rng.below(static_cast<int>(ActionKind::kCount)));
    if (plan == BodyPlan::kBiped ? !bipedKind(k) : !quadrupedKind(k)) continue;
    const Pace pace = static_cast<Pace>(rng.below(3));
    const double turn = rng.chance(0.5) ? rng.uniform(-400, 400) : 0;
    const Side side = static_cast<Side>(rng.below(4));
    ActionSpec a = act(k, pace, turn, rng.below(6), side);
    a.duration_s = rng.uniform(0.5, 8);
    out.push_back(a);
  }
  return out;
}

// "an" before a vowel sound, "a" before a consonant sound ("a european", "a one-legged hop",
// "a u-turn").
void checkArticles(const std::string& c) {
  const auto ws = words(c);
  for (size_t i = 0; i + 1 < ws.size(); ++i) {
    const std::string& w = ws[i + 1];
    const bool vowel = std::string("aeiou").find(w[0]) != std::string::npos;
    const bool consonant_sound = w.rfind("eu", 0) == 0 || w.rfind("uni", 0) == 0 ||
                                 w.rfind("one", 0) == 0 || w.rfind("use", 0) == 0 ||
                                 w.rfind("u-", 0) == 0;
    INFO(c);
    if (ws[i] == "a") CHECK((!vowel || consonant_sound));
    if (ws[i] == "an") CHECK((vowel && !consonant_sound));
  }
}

}  // namespace

TEST_CASE("captions: the same seed gives the same captions, other seeds vary", "[caption]") {
  const std::vector<ActionSpec> plan = {act(ActionKind::kWalk, Pace::kSlow, 90),
                                        act(ActionKind::kSit)};
  for (const Species& s : {man(), tiger()}) {
    std::set<std::vector<std::string>> seen;
    for (uint64_t seed = 0; seed < 20; ++seed) {
      const auto a = captions(s, plan, seed);
      CHECK(a == captions(s, plan, seed));
      seen.insert(a);
    }
    CHECK(seen.size() >= 15);
  }
}

TEST_CASE("captions: 2-3 distinct, lower case, one sentence end, no template left", "[caption]") {
  Rng plan_rng(7);
  for (const Species& s : {man(), woman(), tiger(), horse(), genericPerson(), genericBeast()}) {
    for (uint64_t seed = 0; seed < 300; ++seed) {
      const auto plan = randomPlan(s.plan, plan_rng);
      const auto c = captions(s, plan, seed);
      REQUIRE(c.size() >= 2);
      REQUIRE(c.size() <= 3);
      CHECK(std::set<std::string>(c.begin(), c.end()).size() == c.size());
      for (const std::string& t : c) {
        INFO(t);
        CHECK(t.size() > 8);
        CHECK(t.back() == '.');
        CHECK(!contains(t, ".."));
        CHECK(!contains(t, "  "));
        CHECK(!contains(t, " ,"));
        CHECK(!contains(t, " ."));
        CHECK(t.find_first_of("^{}_~()/") == std::string::npos);
        CHECK(!contains(t, "unknown"));
        checkArticles(t);
        CHECK(std::none_of(t.begin(), t.end(),
                           [](char ch) { return std::isupper(static_cast<unsigned char>(ch)); }));
      }
    }
  }
}

TEST_CASE("captions: every action kind has at least five phrasings", "[caption]") {
  for (int k = 0; k < static_cast<int>(ActionKind::kCount); ++k) {
    const auto kind = static_cast<ActionKind>(k);
    const int repeats = 3;
    const Side side = kind == ActionKind::kPunch ? Side::kRight : Side::kLeft;
    std::vector<Species> bodies;
    if (bipedKind(kind)) bodies.push_back(genericPerson());
    if (quadrupedKind(kind)) bodies.push_back(genericBeast());
    for (const Species& s : bodies) {
      // Normal pace, no turn: the variety has to come from the verb phrases themselves.
      std::set<std::string> phrasings;
      for (uint64_t seed = 0; seed < 400; ++seed)
        for (const std::string& c :
             captions(s, {act(kind, Pace::kNormal, 0, repeats, side)}, seed)) {
          const std::string p = stripSubject(c);
          INFO(c);
          CHECK(!p.empty());
          phrasings.insert(p);
        }
      INFO(actionName(kind) << " for " << s.id);
      CHECK(phrasings.size() >= 5);
    }
  }
}

TEST_CASE("captions: turn sides follow the sign of turn_deg, small turns are not mentioned",
          "[caption]") {
  const std::vector<std::string> turn_words = {"turn",   "left",   "right", "circl",  "curv",
                                               "around", "arc",    "veer",  "pivot",  "rotat",
                                               "spin",   "u-turn", "loop",  "quarter"};
  for (const Species& s : {man(), tiger()}) {
    const ActionKind fast = s.plan == BodyPlan::kBiped ? ActionKind::kRun : ActionKind::kTrot;
    for (ActionKind kind : {ActionKind::kWalk, fast, ActionKind::kWalkBackward,
                            ActionKind::kTurnInPlace, ActionKind::kJump}) {
      const bool on_the_spot = kind == ActionKind::kTurnInPlace || kind == ActionKind::kJump;
      for (double deg : {50.0, 90.0, 135.0, 180.0, 250.0, 360.0}) {
        for (double sign : {1.0, -1.0}) {
          const double turn = sign * deg;
          for (uint64_t seed = 0; seed < 40; ++seed) {
            for (const std::string& c : captions(s, {act(kind, Pace::kNormal, turn)}, seed)) {
              INFO(c << " (turn " << turn << ")");
              // Positive turn_deg is a left turn: the other side is never said.
              CHECK(!hasWord(c, turn > 0 ? "right" : "left"));
              if (deg < 150 || (deg >= 210 && deg < 300))
                CHECK(hasWord(c, turn > 0 ? "left" : "right"));
              if (deg == 180.0)
                CHECK((contains(c, "around") || contains(c, "opposite") ||
                       contains(c, "other way") || contains(c, "u-turn") || contains(c, "half") ||
                       contains(c, "about-face")));
              if (deg >= 300 && !on_the_spot) CHECK(contains(c, "circl"));
              if (deg >= 300 && on_the_spot)
                CHECK(
                    (contains(c, "full") || contains(c, "all the way") || contains(c, "complete")));
            }
          }
        }
      }
      for (double turn : {0.0, 10.0, -30.0, 44.0, -44.9}) {
        for (uint64_t seed = 0; seed < 60; ++seed)
          for (const std::string& c : captions(s, {act(kind, Pace::kNormal, turn)}, seed)) {
            INFO(c << " (turn " << turn << ")");
            CHECK(!hasStem(c, turn_words));
            if (std::abs(turn) >= 15) CHECK(!contains(c, "straight ahead"));
            if (std::abs(turn) >= 15) CHECK(!contains(c, "straight line"));
          }
      }
    }
  }
}

// Returns the captions' joiner forms seen, after checking play order in each caption.
std::set<std::string> checkOrder(const Species& s, const std::vector<ActionSpec>& plan,
                                 const std::vector<std::vector<std::string>>& stems) {
  std::set<std::string> forms;
  for (uint64_t seed = 0; seed < 300; ++seed) {
    for (const std::string& c : captions(s, plan, seed)) {
      const std::string chrono = chronological(c);
      INFO(c << "  ->  " << chrono);
      int last = -1;
      for (const auto& st : stems) {
        const int at = firstStem(chrono, st);
        CHECK(at > last);
        last = at;
      }
      if (contains(c, " then ")) forms.insert("then");
      if (contains(c, " before ")) forms.insert("before");
      if (contains(c, "after that")) forms.insert("after that");
      if (contains(c, "followed by")) forms.insert("followed by");
      if (c.rfind("after ", 0) == 0) forms.insert("after leading");
      if (chrono != c) forms.insert("after trailing");
    }
  }
  return forms;
}

TEST_CASE("captions: sequences keep the play order, whatever the joiner", "[caption]") {
  const std::vector<std::string> walk = {"walk", "stroll", "ambl",  "strid", "step",
                                         "mov",  "head",   "mak",   "march", "saunter",
                                         "hurr", "pad",    "lumber"};
  const std::vector<std::string> sit = {"sit", "seat", "settl", "haunch"};
  const std::vector<std::string> lie = {"lie", "lies", "lying", "reclin", "bed", "settl"};
  const std::vector<std::string> jump = {"jump", "leap", "spring"};
  for (const Species& s : {man(), tiger()}) {
    const auto forms = checkOrder(s, {act(ActionKind::kWalk), act(ActionKind::kSit)}, {walk, sit});
    // Every joiner of the issue shows up for two-action plans.
    for (const char* f :
         {"then", "before", "after that", "followed by", "after leading", "after trailing"})
      CHECK(forms.count(f) == 1);
    checkOrder(s, {act(ActionKind::kSit), act(ActionKind::kWalk)}, {sit, walk});
    checkOrder(s, {act(ActionKind::kWalk), act(ActionKind::kLieDown)}, {walk, lie});
    checkOrder(s, {act(ActionKind::kJump), act(ActionKind::kWalk), act(ActionKind::kSit)},
               {jump, walk, sit});
    checkOrder(s, {act(ActionKind::kSit), act(ActionKind::kJump), act(ActionKind::kWalk)},
               {sit, jump, walk});
  }
}

TEST_CASE("captions: repeats are counted", "[caption]") {
  const std::map<int, std::vector<std::string>> count_words = {
      {2, {"twice", "two", "2"}}, {3, {"three", "3"}}, {4, {"four", "4"}}};
  const std::vector<std::string> any_count = {"twice", "two", "2", "three", "3", "four", "4"};
  for (ActionKind kind :
       {ActionKind::kJump, ActionKind::kClap, ActionKind::kSquat, ActionKind::kJumpingJacks,
        ActionKind::kKick, ActionKind::kPunch, ActionKind::kWave}) {
    std::set<std::string> forms_of_four;
    for (int n : {1, 2, 3, 4}) {
      for (uint64_t seed = 0; seed < 60; ++seed)
        for (const std::string& c :
             captions(man(), {act(kind, Pace::kNormal, 0, n, Side::kLeft)}, seed)) {
          INFO(c << " (repeats " << n << ")");
          if (n == 1) {
            for (const std::string& w : any_count) CHECK(!hasWord(c, w));
          } else {
            bool counted = false;
            for (const std::string& w : count_words.at(n)) counted = counted || hasWord(c, w);
            CHECK(counted);
          }
          if (n == 4 && contains(c, "4 ")) forms_of_four.insert("4");
          if (n == 4 && contains(c, "four")) forms_of_four.insert("four");
        }
    }
    INFO(actionName(kind));
    CHECK(forms_of_four.size() == 2);  // both "four" and "4" are written
  }
  // A jump count also works for animals.
  for (uint64_t seed = 0; seed < 30; ++seed)
    for (const std::string& c :
         captions(tiger(), {act(ActionKind::kJump, Pace::kNormal, 0, 2)}, seed)) {
      INFO(c);
      CHECK((hasWord(c, "twice") || hasWord(c, "two") || hasWord(c, "2")));
    }
}

TEST_CASE("captions: limbs and sideways steps name the side of the spec", "[caption]") {
  for (Side side : {Side::kLeft, Side::kRight}) {
    const std::string said = side == Side::kLeft ? "left" : "right";
    const std::string other = side == Side::kLeft ? "right" : "left";
    for (ActionKind kind : {ActionKind::kWave, ActionKind::kKick, ActionKind::kPunch,
                            ActionKind::kSidestep, ActionKind::kHop})
      for (uint64_t seed = 0; seed < 40; ++seed)
        for (const std::string& c :
             captions(woman(), {act(kind, Pace::kNormal, 0, 1, side)}, seed)) {
          INFO(c);
          CHECK(hasWord(c, said));
          CHECK(!hasWord(c, other));
          if (kind == ActionKind::kWave) CHECK((hasStem(c, {"hand", "arm"})));
          // "throws a left punch" names the side through the punch itself.
          if (kind == ActionKind::kPunch) CHECK((hasStem(c, {"hand", "fist", "arm", "punch"})));
          if (kind == ActionKind::kKick || kind == ActionKind::kHop)
            CHECK((hasStem(c, {"leg", "foot"})));
          if (kind == ActionKind::kSidestep) CHECK((hasStem(c, {"side"})));
        }
  }
  for (uint64_t seed = 0; seed < 40; ++seed) {
    for (const std::string& c :
         captions(man(), {act(ActionKind::kPunch, Pace::kNormal, 0, 3, Side::kBoth)}, seed)) {
      INFO(c);
      CHECK((contains(c, "alternat") || contains(c, "both") || contains(c, "left and right")));
    }
    for (const Species& s : {man(), horse()})
      for (const std::string& c : captions(s, {act(ActionKind::kWalkBackward)}, seed)) {
        INFO(c);
        CHECK((contains(c, "back") || contains(c, "reverse")));
        CHECK(!hasStem(c, {"forward", "ahead"}));
      }
  }
}

TEST_CASE("captions: speed words agree with the pace", "[caption]") {
  const std::vector<std::string> fast_words = {"quick", "brisk", "fast", "swift", "hurr", "rapid",
                                               "strid", "march", "dash", "race",  "rush", "speed"};
  const std::vector<std::string> slow_words = {"slow", "leisure", "stroll",  "ambl",     "saunter",
                                               "easy", "gentl",   "relaxed", "unhurried"};
  for (const Species& s : {man(), horse()}) {
    for (ActionKind kind : {ActionKind::kWalk, ActionKind::kTrot, ActionKind::kWalkBackward}) {
      int slow_said = 0, fast_said = 0;
      for (uint64_t seed = 0; seed < 80; ++seed) {
        for (const std::string& c : captions(s, {act(kind, Pace::kSlow)}, seed)) {
          INFO(c);
          CHECK(!hasStem(c, fast_words));
          slow_said += hasStem(c, slow_words);
        }
        for (const std::string& c : captions(s, {act(kind, Pace::kFast)}, seed)) {
          INFO(c);
          CHECK(!hasStem(c, slow_words));
          fast_said += hasStem(c, fast_words);
        }
      }
      CHECK(slow_said > 40);
      CHECK(fast_said > 40);
    }
  }
  // A sprint is never called slow, even at the slow end of its range.
  for (uint64_t seed = 0; seed < 80; ++seed)
    for (const std::string& c : captions(man(), {act(ActionKind::kGallop, Pace::kSlow)}, seed)) {
      INFO(c);
      CHECK(!hasStem(c, slow_words));
    }
}

TEST_CASE("captions: people are named by build with matching pronouns", "[caption]") {
  const std::map<std::string, std::vector<std::string>> build_nouns = {
      {"human_adult_man", {"man", "guy"}},
      {"human_adult_woman", {"woman", "lady"}},
      {"human_child_8y", {"child", "kid", "youngster"}},
      {"human_toddler_2y", {"toddler", "child", "kid"}},
      {"human_tall_adult", {"tall"}},
      {"human_heavy_adult", {"heavyset", "heavy", "heavily", "stout"}}};
  const std::vector<ActionSpec> plan = {act(ActionKind::kWave, Pace::kNormal, 0, 2, Side::kLeft),
                                        act(ActionKind::kSit)};
  for (const auto& [id, nouns] : build_nouns) {
    const Species s = makeSpecies(id, "", "human", BodyPlan::kBiped);
    std::set<std::string> first_words;
    int by_build = 0;
    for (uint64_t seed = 0; seed < 100; ++seed) {
      for (const std::string& c : captions(s, plan, seed)) {
        INFO(c);
        first_words.insert(words(c)[0]);
        for (const std::string& n : nouns) by_build += hasWord(c, n) ? 1 : 0;
        CHECK(!hasWord(c, "its"));
        if (id == "human_adult_man") CHECK(!hasAnyWord(c, {"her", "she", "herself"}));
        if (id == "human_adult_woman") CHECK(!hasWord(c, "his"));
        if (id == "human_adult_woman") CHECK(!hasWord(c, "himself"));
        if (id == "human_adult_woman") CHECK(!hasWord(c, "he"));
        // Neutral names take "their".
        if (c.rfind("someone ", 0) == 0 || c.rfind("a person ", 0) == 0)
          CHECK(!hasAnyWord(c, {"his", "her", "he", "she", "himself", "herself"}));
      }
    }
    INFO(id);
    CHECK(by_build > 20);
    CHECK(first_words.count("someone") == 1);
  }
}

TEST_CASE("captions: every species of the measurements table is named, with its article",
          "[caption]") {
  const auto csv_path = test::sharedPath("species/measurements.csv");
  if (csv_path.empty()) return;
  const CsvTable table = readCsv(csv_path);
  // Species::family values, as the species table builder assigns them.
  const std::map<std::string, std::string> family_of_prefix = {
      {"human", "human"},
      {"domestic_cat", "felid"},
      {"lion", "felid"},
      {"tiger", "felid"},
      {"leopard", "felid"},
      {"cheetah", "felid"},
      {"eurasian_lynx", "felid"},
      {"jaguar", "felid"},
      {"puma", "felid"},
      {"dog", "canid"},
      {"gray_wolf", "canid"},
      {"red_fox", "canid"},
      {"coyote", "canid"},
      {"golden_jackal", "canid"},
      {"horse", "equid"},
      {"pony", "equid"},
      {"donkey", "equid"},
      {"plains_zebra", "equid"},
      {"cow", "bovid"},
      {"american_bison", "bovid"},
      {"water_buffalo", "bovid"},
      {"goat", "bovid"},
      {"sheep", "bovid"},
      {"impala", "bovid"},
      {"thomsons_gazelle", "bovid"},
      {"blue_wildebeest", "bovid"},
      {"red_deer", "cervid"},
      {"white_tailed_deer", "cervid"},
      {"moose", "cervid"},
      {"reindeer", "cervid"},
      {"elk_wapiti", "cervid"},
      {"brown_bear", "ursid"},
      {"polar_bear", "ursid"},
      {"american_black_bear", "ursid"},
      {"giant_panda", "ursid"},
      {"african_bush_elephant", "elephantid"},
      {"asian_elephant", "elephantid"},
      {"giraffe", "giraffid"},
      {"okapi", "giraffid"},
      {"dromedary", "camelid"},
      {"llama", "camelid"},
      {"hippopotamus", "hippopotamid"},
      {"white_rhinoceros", "rhinocerotid"},
      {"domestic_pig", "suid"},
      {"wild_boar", "suid"},
      {"european_rabbit", "leporid"},
      {"european_hare", "leporid"},
      {"capybara", "rodent"},
      {"eastern_gray_squirrel", "rodent"},
      {"brown_rat", "rodent"},
      {"raccoon", "procyonid"},
      {"european_badger", "mustelid"},
      {"eurasian_otter", "mustelid"},
      {"red_kangaroo", "macropodid"},
      {"spotted_hyena", "hyaenid"},
      {"meerkat", "herpestid"},
      {"komodo_dragon", "varanid"},
      {"nile_crocodile", "crocodylid"}};
  std::set<std::string> all_first_mentions;
  for (const auto& row : table.rows) {
    const std::string id = row.at("species");
    const std::string common = row.at("common_name");
    std::string family;
    for (const auto& [prefix, fam] : family_of_prefix)
      if (id.rfind(prefix, 0) == 0) family = fam;
    const Species s =
        makeSpecies(id, common, family,
                    row.at("body_plan") == "biped" ? BodyPlan::kBiped : BodyPlan::kQuadruped);
    // The head noun of the common name: "tiger (bengal, male)" -> "tiger",
    // "puma / cougar (male)" -> "cougar", "child ~8 years" -> "child".
    std::string head = common.substr(0, common.find_first_of("(,~"));
    std::transform(head.begin(), head.end(), head.begin(),
                   [](unsigned char ch) { return std::tolower(ch); });
    const auto head_words = words(head);
    REQUIRE(!head_words.empty());
    const std::string noun = head_words.back();
    int named = 0;
    for (uint64_t seed = 0; seed < 60; ++seed) {
      const auto plan = s.plan == BodyPlan::kBiped
                            ? std::vector<ActionSpec>{act(ActionKind::kStandStill)}
                            : std::vector<ActionSpec>{act(ActionKind::kSit)};
      for (const std::string& c : captions(s, plan, seed)) {
        INFO(id << ": " << c);
        const auto ws = words(c);
        REQUIRE(ws.size() >= 3);
        CHECK((ws[0] == "a" || ws[0] == "an" || ws[0] == "the" || ws[0] == "someone"));
        CHECK(!contains(c, "unknown"));
        CHECK(!contains(c, ","));
        if (s.plan == BodyPlan::kQuadruped) CHECK(!hasAnyWord(c, {"his", "her", "their"}));
        named += hasWord(c, noun) ? 1 : 0;
        checkArticles(c);
        if (ws[0] == "a" || ws[0] == "an") all_first_mentions.insert(ws[0] + " " + ws[1]);
      }
    }
    INFO(id << " should be called '" << noun << "' at least sometimes");
    CHECK(named > 0);
  }
  CHECK(all_first_mentions.count("an okapi") == 1);
  CHECK(all_first_mentions.count("an african") == 1);
  CHECK(all_first_mentions.count("a european") == 1);
  CHECK(all_first_mentions.count("an european") == 0);
}

TEST_CASE("captions: family nouns fit the species", "[caption]") {
  // "the big cat" is said of a tiger, never of a house cat; both are "the feline".
  const Species house_cat =
      makeSpecies("domestic_cat", "domestic cat", "felid", BodyPlan::kQuadruped);
  bool tiger_big = false, tiger_feline = false, cat_feline = false;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    for (const std::string& c : captions(tiger(), {act(ActionKind::kStandStill)}, seed)) {
      tiger_big = tiger_big || contains(c, "the big cat");
      tiger_feline = tiger_feline || contains(c, "the feline");
    }
    for (const std::string& c : captions(house_cat, {act(ActionKind::kStandStill)}, seed)) {
      INFO(c);
      CHECK(!contains(c, "big cat"));
      cat_feline = cat_feline || contains(c, "the feline");
    }
  }
  CHECK(tiger_big);
  CHECK(tiger_feline);
  CHECK(cat_feline);
}

TEST_CASE("captions: idle actions after sitting or lying down keep that posture", "[caption]") {
  for (const Species& s : {man(), horse()}) {
    for (uint64_t seed = 0; seed < 60; ++seed) {
      // Down, idle, then up: "stands still" would be false while lying.
      for (const std::string& c :
           captions(s, {act(ActionKind::kLieDown), act(ActionKind::kStandStill)}, seed)) {
        INFO(c);
        CHECK(!hasStem(c, {"stand", "wait"}));
        CHECK(hasStem(c, {"lie", "lies", "lying", "rest", "reclin", "bed", "settl"}));
      }
      for (const std::string& c :
           captions(s, {act(ActionKind::kSit), act(ActionKind::kStandStill)}, seed)) {
        INFO(c);
        CHECK(!hasStem(c, {"stand", "wait"}));
      }
      for (const std::string& c : captions(
               s, {act(ActionKind::kSit), act(ActionKind::kLookAround), act(ActionKind::kStandUp)},
               seed)) {
        INFO(c);
        CHECK((contains(c, "while sitting") || contains(c, "from a sitting position")));
      }
      for (const std::string& c :
           captions(s, {act(ActionKind::kLieDown), act(ActionKind::kSit)}, seed)) {
        INFO(c);
        CHECK((contains(c, " up") || contains(c, "sitting position")));
      }
    }
  }
}
