#include "core/species_condition.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "core/species_table.h"
#include "core/wordnet_lookup.h"
#include "tests/test_paths.h"

using namespace xmogen;

namespace {

double sim(const char* a, const char* b) {
  return conditionSimilarity(speciesCondition(a), speciesCondition(b));
}

// The cosine the hashed vector approximates: depth-weighted overlap of the two closures.
double exactSimilarity(const HypernymChain& a, const HypernymChain& b) {
  std::map<std::string, double> wa;
  double na = 0, nb = 0, dot = 0;
  for (const HypernymSynset& s : a.closure)
    wa[s.sense_key] = s.depth, na += double(s.depth) * s.depth;
  for (const HypernymSynset& s : b.closure) {
    nb += double(s.depth) * s.depth;
    if (auto it = wa.find(s.sense_key); it != wa.end()) dot += it->second * s.depth;
  }
  return dot / std::sqrt(na * nb);
}

// Splits one CSV line, honouring double-quoted fields ("a, b" and "" escapes).
std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"')
        out.back() += '"', ++i;
      else if (c == '"')
        quoted = false;
      else
        out.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  return out;
}

const std::vector<std::string> kCandidates = {"tiger",
                                              "lion",
                                              "leopard",
                                              "domestic_cat",
                                              "gray_wolf",
                                              "horse",
                                              "Labrador_retriever",
                                              "human_adult_man",
                                              "adult man",
                                              "giraffe",
                                              "okapi"};

template <typename F>
UnknownSpeciesName expectRefusal(F&& f) {
  try {
    f();
  } catch (const UnknownSpeciesName& e) {
    return e;
  }
  FAIL("expected UnknownSpeciesName");
  throw std::logic_error("unreachable");
}

}  // namespace

TEST_CASE("condition: unseen felid lynx is closer to cat than to horse", "[species][condition]") {
  const double cat = sim("lynx", "cat"), horse = sim("lynx", "horse");
  INFO("lynx-cat " << cat << " lynx-horse " << horse);
  CHECK(cat > horse + 0.2);
  CHECK(sim("lynx", "tiger") > horse);
}

TEST_CASE("condition: okapi is closer to giraffe than to wolf", "[species][condition]") {
  const double giraffe = sim("okapi", "giraffe"), wolf = sim("okapi", "wolf");
  INFO("okapi-giraffe " << giraffe << " okapi-wolf " << wolf);
  CHECK(giraffe > wolf + 0.2);
}

TEST_CASE("condition: tiger resolves to the animal, not the fierce person",
          "[species][condition]") {
  const HypernymChain c = animalHypernymChain("tiger");
  CHECK(c.kind == HypernymChain::Kind::kAnimal);
  CHECK(c.sense_number == 2);  // sense 1 is "a fierce or audacious person"
  CHECK(c.contains("feline"));
  CHECK(c.contains("big_cat"));
  CHECK_FALSE(c.contains("person"));
  REQUIRE(c.synsets_from_leaf_to_root.size() >= 3);
  CHECK(c.synsets_from_leaf_to_root.front() == "tiger");
  CHECK(c.synsets_from_leaf_to_root[1] == "big_cat");
  CHECK(c.synsets_from_leaf_to_root.back() == "entity");
  CHECK(c.sense_gloss.find("feline") != std::string::npos);
}

TEST_CASE("condition: person, man and child are persons and closer to each other than to dog",
          "[species][condition]") {
  for (const char* name : {"person", "man", "child", "woman", "toddler"}) {
    const HypernymChain c = animalHypernymChain(name);
    INFO(name);
    CHECK(c.kind == HypernymChain::Kind::kPerson);
    CHECK(c.contains("person"));
    CHECK_FALSE(c.contains("hominid"));  // "man" must not become the genus Homo
  }
  const char* people[] = {"person", "man", "child"};
  for (const char* a : people) {
    for (const char* b : people) {
      if (a == b) continue;
      INFO(a << "-" << b << " " << sim(a, b) << " vs " << a << "-dog " << sim(a, "dog"));
      CHECK(sim(a, b) > sim(a, "dog"));
    }
  }
  CHECK(sim("man", "woman") > sim("man", "dog") + 0.2);
}

TEST_CASE("condition: relatives rank above distant species", "[species][condition]") {
  CHECK(sim("dog", "wolf") > sim("dog", "horse"));
  CHECK(sim("horse", "zebra") > sim("horse", "cow"));
  CHECK(sim("lion", "tiger") > sim("lion", "wolf"));
  CHECK(sim("wolf", "fox") > sim("wolf", "bear"));
  CHECK(sim("African_elephant", "Indian_elephant") > sim("African_elephant", "hippopotamus"));
  CHECK(sim("Komodo_dragon", "Nile_crocodile") > sim("Komodo_dragon", "dog"));
}

TEST_CASE("condition: hashed cosine tracks the exact depth-weighted overlap",
          "[species][condition]") {
  const char* names[] = {"lynx",  "cat",    "horse",      "okapi",    "giraffe",
                         "wolf",  "man",    "woman",      "dog",      "kangaroo",
                         "zebra", "moose",  "brown_bear", "capybara", "Komodo_dragon",
                         "child", "donkey", "wapiti",     "meerkat",  "pig"};
  double worst = 0, sum2 = 0;
  int pairs = 0;
  for (const char* a : names) {
    for (const char* b : names) {
      if (a == b) continue;
      const double err =
          std::abs(sim(a, b) - exactSimilarity(animalHypernymChain(a), animalHypernymChain(b)));
      worst = std::max(worst, err);
      sum2 += err * err;
      ++pairs;
    }
  }
  const double rms = std::sqrt(sum2 / pairs);
  INFO("|hashed - exact| over " << pairs << " pairs: rms " << rms << ", max " << worst);
  CHECK(rms < 0.08);    // header: 0.049 over the species table, ~1/sqrt(256)
  CHECK(worst < 0.25);  // header: 0.19 at worst over the table
}

TEST_CASE("condition: every wordnet_lemma of the species table resolves", "[species][condition]") {
  const auto csv = test::sharedPath("species/measurements.csv");
  if (csv.empty()) return;
  std::ifstream in(csv);
  REQUIRE(in);
  std::string line;
  REQUIRE(std::getline(in, line));
  const std::vector<std::string> header = splitCsv(line);
  const auto col = std::find(header.begin(), header.end(), "wordnet_lemma") - header.begin();
  REQUIRE(size_t(col) < header.size());
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> f = splitCsv(line);
    REQUIRE(size_t(col) < f.size());
    INFO("species " << f[0] << ", lemma '" << f[col] << "'");
    HypernymChain c;
    REQUIRE_NOTHROW(c = animalHypernymChain(f[col]));
    CHECK(c.contains(c.kind == HypernymChain::Kind::kPerson ? "person" : "animal"));
    ++rows;
  }
  CHECK(rows >= 40);
}

TEST_CASE("condition: every species of the shipped table resolves, and its names suggest",
          "[species][condition]") {
  const SpeciesTable& table = builtinSpecies();
  REQUIRE(table.size() >= 40);
  std::vector<std::string> candidates;
  for (const Species& s : table.all()) {
    INFO("species " << s.id << ", lemma '" << s.wordnet_lemma << "'");
    CHECK_NOTHROW(speciesCondition(s.wordnet_lemma));
    candidates.insert(candidates.end(), {s.id, s.display_name, s.wordnet_lemma});
  }
  const UnknownSpeciesName e = expectRefusal([&] { speciesCondition("tigre", candidates); });
  REQUIRE_FALSE(e.suggestions().empty());
  CHECK(e.suggestions().front() == "tiger");
}

TEST_CASE("condition: a word not in WordNet is refused with suggestions", "[species][condition]") {
  const UnknownSpeciesName e = expectRefusal([] { speciesCondition("xyzzyq", kCandidates); });
  CHECK(e.reason() == UnknownSpeciesName::Reason::kNotInWordNet);
  CHECK(e.name() == "xyzzyq");
  CHECK_FALSE(e.suggestions().empty());
  const std::string msg = e.what();
  CHECK(msg.find("'xyzzyq'") != std::string::npos);
  CHECK(msg.find("not a noun in WordNet") != std::string::npos);
  CHECK(msg.find("nearest known names") != std::string::npos);

  // Without candidates there is nothing to compare with, and the message says how to get some.
  const UnknownSpeciesName bare = expectRefusal([] { animalHypernymChain("xyzzyq"); });
  CHECK(bare.suggestions().empty());
  CHECK(std::string(bare.what()).find("candidates") != std::string::npos);
}

TEST_CASE("condition: a typo gets the near miss from the candidates", "[species][condition]") {
  const UnknownSpeciesName e = expectRefusal([] { speciesCondition("tigre", kCandidates); });
  REQUIRE_FALSE(e.suggestions().empty());
  CHECK(e.suggestions().front() == "tiger");
  CHECK(std::string(e.what()).find("did you mean: tiger") != std::string::npos);
  // One word of a multi-word candidate counts: "labrodor" -> "Labrador_retriever".
  const auto near = nearMisses("labrodor", kCandidates);
  CHECK(std::find(near.begin(), near.end(), "Labrador_retriever") != near.end());
}

TEST_CASE("condition: WordNet's base form is suggested for an inflected name",
          "[species][condition]") {
  const UnknownSpeciesName e = expectRefusal([] { animalHypernymChain("wolves"); });
  REQUIRE_FALSE(e.suggestions().empty());
  CHECK(e.suggestions().front() == "wolf");
}

TEST_CASE("condition: a noun that is no animal or person is refused with the reason",
          "[species][condition]") {
  const UnknownSpeciesName e = expectRefusal([] { speciesCondition("table"); });
  CHECK(e.reason() == UnknownSpeciesName::Reason::kNotAnAnimal);
  const std::string msg = e.what();
  CHECK(msg.find("none of its") != std::string::npos);
  CHECK(msg.find("animal or a person") != std::string::npos);
  // A word WordNet knows only as another part of speech says so.
  const UnknownSpeciesName adv = expectRefusal([] { speciesCondition("quickly"); });
  CHECK(adv.reason() == UnknownSpeciesName::Reason::kNotInWordNet);
  CHECK(std::string(adv.what()).find("adverb") != std::string::npos);
  CHECK_THROWS_AS(speciesCondition(""), UnknownSpeciesName);
}

TEST_CASE("condition: spellings of a collocation resolve alike", "[species][condition]") {
  CHECK(animalHypernymChain("Gray Wolf").name == "gray_wolf");
  CHECK(animalHypernymChain("labrador retriever").name == "Labrador_retriever");
  CHECK(animalHypernymChain("six footer").name == "six-footer");
  CHECK(speciesCondition("  Domestic Cat ") == speciesCondition("domestic_cat"));
}

TEST_CASE("condition: vector is unit norm, fixed size and bit-identical", "[species][condition]") {
  for (const char* name : {"lynx", "man", "Thomson's_gazelle", "Komodo_dragon"}) {
    const std::vector<float> a = speciesCondition(name);
    // Recompute from scratch (no cache) to show the computation itself is deterministic.
    const std::vector<float> b = conditionFromChain(animalHypernymChain(name));
    REQUIRE(a.size() == size_t(kSpeciesConditionDim));
    REQUIRE(b.size() == a.size());
    CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
    double n2 = 0;
    for (float x : a) n2 += double(x) * x;
    CHECK(std::sqrt(n2) == Approx(1.0).epsilon(1e-6));
    CHECK(conditionSimilarity(a, a) == Approx(1.0).epsilon(1e-6));
  }
  CHECK(sim("lynx", "cat") < 0.999);  // different names are different vectors
  CHECK_THROWS_AS(conditionSimilarity(std::vector<float>(3), std::vector<float>(4)),
                  std::invalid_argument);
}

TEST_CASE("condition: golden values pin the hash across machines", "[species][condition]") {
  // The vector must not change with the compiler or platform: a model trained on one machine is
  // conditioned with vectors computed on another. These are the non-zero buckets of okapi (16
  // synsets x 4 buckets, some shared) under WordNet 3.0; %.9g of a float reads back to the same
  // float, so the check is exact.
  const std::vector<std::pair<int, float>> golden = {
      {3, -0.193624467f},    {6, -0.0691515952f},   {12, 0.124472871f},    {14, 0.0553212762f},
      {16, -0.0968122333f},  {19, 0.013830319f},    {23, 0.13830319f},     {29, -0.221285105f},
      {31, 0.207454786f},    {32, -0.124472871f},   {34, 0.0691515952f},   {35, 0.15213351f},
      {40, 0.165963829f},    {48, 0.0968122333f},   {62, -0.207454786f},   {63, 0.0829819143f},
      {70, -0.0414909571f},  {86, -0.193624467f},   {92, -0.013830319f},   {96, -0.0691515952f},
      {102, -0.221285105f},  {104, 0.165963829f},   {105, 0.0691515952f},  {107, -0.0968122333f},
      {111, 0.13830319f},    {113, -0.0276606381f}, {120, -0.0276606381f}, {131, 0.15213351f},
      {132, -0.110642552f},  {135, 0.179794148f},   {140, -0.0553212762f}, {141, 0.179794148f},
      {149, 0.0414909571f},  {157, -0.15213351f},   {161, -0.13830319f},   {163, 0.013830319f},
      {164, -0.0691515952f}, {165, -0.110642552f},  {170, -0.221285105f},  {175, 0.013830319f},
      {178, -0.193624467f},  {179, 0.0968122333f},  {183, -0.013830319f},  {188, 0.179794148f},
      {189, -0.013830319f},  {200, 0.124472871f},   {206, 0.0276606381f},  {212, 0.0414909571f},
      {213, -0.0829819143f}, {220, 0.0553212762f},  {222, 0.165963829f},   {223, 0.179794148f},
      {240, 0.0829819143f},  {243, 0.193624467f},   {248, 0.207454786f},   {250, -0.221285105f},
      {255, -0.124472871f}};
  const HypernymChain c = animalHypernymChain("okapi");
  REQUIRE(c.closure.size() == 16);
  CHECK(c.closure.front().sense_key == "okapi%1:05:00::");
  CHECK(c.closure.front().depth == 16);
  const std::vector<float> v = conditionFromChain(c);
  std::vector<float> expected(kSpeciesConditionDim, 0.0f);
  for (const auto& [i, x] : golden) expected[i] = x;
  for (int i = 0; i < kSpeciesConditionDim; ++i) {
    INFO("bucket " << i);
    CHECK(v[i] == expected[i]);
  }
}

TEST_CASE("condition: concurrent lookups agree", "[species][condition]") {
  const char* names[] = {"zebra", "moose", "capybara", "meerkat"};
  std::vector<std::vector<float>> results(8);
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] { results[t] = speciesCondition(names[t % 4]); });
  for (std::thread& th : threads) th.join();
  for (int t = 4; t < 8; ++t) CHECK(results[t] == results[t - 4]);
}

TEST_CASE("condition: missing dictionary names the folder searched", "[species][condition]") {
  if (wordnet::isOpen()) {
    WARN("SKIPPED: WordNet already opened in this process (run this test case on its own)");
    return;
  }
  const char* old = std::getenv("WNSEARCHDIR");
  const std::string saved = old ? old : "";
  setenv("WNSEARCHDIR", "/nonexistent/wordnet-dict", 1);
  std::string msg;
  try {
    wordnet::nounSenses("cat");
  } catch (const wordnet::WordNetUnavailable& e) {
    msg = e.what();
  }
  if (old)
    setenv("WNSEARCHDIR", saved.c_str(), 1);
  else
    unsetenv("WNSEARCHDIR");
  CHECK(msg.find("/nonexistent/wordnet-dict") != std::string::npos);
  // A failed open is retried once the environment is right again.
  CHECK_FALSE(wordnet::nounSenses("cat").empty());
}
