#include "models/tokenizer.h"

#include <filesystem>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "core/dataset.h"
#include "core/zoo_dataset.h"
#include "models/vocabulary.h"

using namespace xmogen;

namespace {

// A small zoo shared by the test processes of this binary: written once (atomically, by
// writeZooDataset's rename) and reused, so each CTest process does not pay for synthesis.
std::filesystem::path smallZoo() {
  const auto dir = std::filesystem::temp_directory_path() / "xmogen_tokenizer_test_zoo_60_s5";
  if (std::filesystem::exists(dir / "meta.jsonl")) return dir;
  ZooDatasetOptions o;
  o.out = dir;
  o.clips = 60;
  o.seed = 5;
  o.jobs = 1;
  try {
    writeZooDataset(o, builtinSpecies());
  } catch (const std::runtime_error&) {
    if (!std::filesystem::exists(dir / "meta.jsonl")) throw;  // not a lost race: a real failure
  }
  return dir;
}

std::string fromJsonError(const std::string& text) {
  try {
    Vocabulary::fromJson(text);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

TEST_CASE("tokenizer: captions are lower-cased and punctuation is split off", "[token]") {
  using V = std::vector<std::string>;
  CHECK(splitCaptionWords("The Dog's tail, wagging!") ==
        V{"the", "dog", "'s", "tail", ",", "wagging", "!"});
  CHECK(splitCaptionWords("  a four-legged animal\tdoesn't stop.") ==
        V{"a", "four-legged", "animal", "doesn't", "stop", "."});
  CHECK(splitCaptionWords("jumps 3 times -- then (slowly) sits") ==
        V{"jumps", "3", "times", "-", "-", "then", "(", "slowly", ")", "sits"});
  // Non-ASCII letters stay inside words; a no-break space separates them.
  CHECK(splitCaptionWords("caf\xc3\xa9\xc2\xa0walk") == V{"caf\xc3\xa9", "walk"});
}

TEST_CASE("tokenizer: WordNet lemmatisation of caption words", "[token]") {
  CHECK(lemmatiseWord("walks") == "walk");
  CHECK(lemmatiseWord("running") == "run");
  CHECK(lemmatiseWord("wolves") == "wolf");
  CHECK(lemmatiseWord("jumped") == "jump");
  CHECK(lemmatiseWord("grazing") == "graze");
  CHECK(lemmatiseWord("feet") == "foot");
  CHECK(lemmatiseWord("ran") == "run");
  CHECK(lemmatiseWord("lying") == "lie");
  CHECK(lemmatiseWord("swinging") == "swing");  // not the rarer "swinge"
  // Words that are directions or places in a motion caption keep their spelling instead of
  // WordNet's exception-list readings (leave, grind), and function words are left alone.
  CHECK(lemmatiseWord("left") == "left");
  CHECK(lemmatiseWord("ground") == "ground");
  CHECK(lemmatiseWord("as") == "as");
  CHECK(lemmatiseWord("its") == "its");
  CHECK(lemmatiseWord("3") == "3");
  CHECK(captionLemmas("A wolf walks; the wolves were running.") ==
        std::vector<std::string>{"a", "wolf", "walk", ";", "the", "wolf", "be", "run", "."});
}

TEST_CASE("tokenizer: unknown words map to an in-vocabulary WordNet synonym or hypernym",
          "[token]") {
  const Vocabulary v = Vocabulary::build({"a person walks forward", "the man runs and jumps"}, 1);
  const Tokenizer t(v, 16);
  // stroll is not in the vocabulary; its hypernym walk is.
  WordResolution r = t.resolve("strolls");
  CHECK(r.lemma == "stroll");
  CHECK(r.token == "walk");
  CHECK(r.kind == WordResolution::Kind::kHypernym);
  CHECK(r.id == *v.find("walk"));
  CHECK(t.resolve("walked").kind == WordResolution::Kind::kExact);
  CHECK(t.resolve("Walked").token == "walk");
  // zzyzx is in no dictionary.
  CHECK(t.resolve("zzyzx").id == Vocabulary::kUnk);
  CHECK(t.resolve("zzyzx").token == "<unk>");

  // With stroll in the vocabulary, saunter (same synset) maps to it as a synonym.
  const Tokenizer t2(Vocabulary::build({"a dog strolls", "a dog walks"}, 1), 16);
  CHECK(t2.resolve("saunters").token == "stroll");
  CHECK(t2.resolve("saunters").kind == WordResolution::Kind::kSynonym);

  const std::vector<int64_t> ids = t.encode("The person strolls forward");
  REQUIRE(ids.size() == 4);
  CHECK(ids[0] == *v.find("the"));
  CHECK(ids[2] == *v.find("walk"));
}

TEST_CASE("tokenizer: bad captions are refused with the reason, long ones are cut", "[token]") {
  const Tokenizer t(Vocabulary::build({"a person walks"}, 1), 8);
  CHECK_THROWS_WITH(t.encode(""), Catch::Contains("empty or only whitespace"));
  CHECK_THROWS_WITH(t.encode(" \t\r\n "), Catch::Contains("empty or only whitespace"));
  CHECK_THROWS_WITH(t.encode("walk \xff"),
                    Catch::Contains("not valid UTF-8") && Catch::Contains("byte 5"));
  CHECK_THROWS_WITH(t.encode("a \xc0\xaf"), Catch::Contains("not valid UTF-8"));  // overlong '/'
  CHECK_THROWS_WITH(t.encode("a \xed\xa0\x80"), Catch::Contains("not valid UTF-8"));  // surrogate
  CHECK_THROWS_WITH(t.encode("caf\xc3"), Catch::Contains("not valid UTF-8"));  // cut sequence
  CHECK_THROWS_WITH(t.encode(std::string(10000, 'a')),
                    Catch::Contains("10000 bytes") && Catch::Contains("at most 2000"));
  CHECK_THROWS_AS(t.encode(std::string(10000, 'a')), std::invalid_argument);
  // Documented truncation: more words than max_words keeps the first max_words.
  std::string many;
  for (int i = 0; i < 40; ++i) many += "walk ";
  CHECK(t.encode(many).size() == 8);
  // A batch names the caption that failed.
  CHECK_THROWS_WITH(t.encodeBatch({"a person walks", "  "}), Catch::Contains("caption 1"));
}

TEST_CASE("tokenizer: batches pad on the right and mark the padding", "[token]") {
  const Vocabulary v = Vocabulary::build({"a person walks forward", "a dog runs"}, 1);
  const Tokenizer t(v, 8);
  const TokenizedBatch b = t.encodeBatch({"a dog runs", "a person walks forward"}, 6);
  REQUIRE(b.ids.sizes() == torch::IntArrayRef({2, 6}));
  REQUIRE(b.padding.sizes() == torch::IntArrayRef({2, 6}));
  CHECK(b.padding[0].sum().item<int64_t>() == 3);
  CHECK(b.padding[1].sum().item<int64_t>() == 2);
  CHECK(b.ids[0][3].item<int64_t>() == Vocabulary::kPad);
  CHECK(b.ids[1][3].item<int64_t>() == *v.find("forward"));
  CHECK_FALSE(b.padding[1][3].item<bool>());
}

TEST_CASE("tokenizer vocabulary: built from the training captions, rare words dropped", "[token]") {
  const std::vector<std::string> captions{"a dog walks", "a dog runs", "the zebra walks"};
  const Vocabulary all = Vocabulary::build(captions, 1);
  CHECK(all.token(Vocabulary::kPad) == "<pad>");
  CHECK(all.token(Vocabulary::kUnk) == "<unk>");
  // Most frequent first, ties alphabetical: a, dog, walk (2 each), then run, the, zebra.
  CHECK(all.token(2) == "a");
  CHECK(all.token(3) == "dog");
  CHECK(all.token(4) == "walk");
  CHECK(all.size() == 2 + 6);
  const Vocabulary common = Vocabulary::build(captions, 2);
  CHECK(common.size() == 2 + 3);
  CHECK_FALSE(common.find("zebra"));
  CHECK(common.count(*common.find("walk")) == 2);
  CHECK_THROWS_AS(Vocabulary::build(captions, 0), std::invalid_argument);
}

TEST_CASE("tokenizer vocabulary: JSON round trip on a zoo, and corrupted files are refused",
          "[token]") {
  const Dataset data = Dataset::open(smallZoo());
  const Vocabulary v = buildVocabulary(data, 1);
  CHECK(v.size() > 50);  // a zoo's captions use well over fifty lemmas
  CHECK(v.find("walk"));
  CHECK_FALSE(v.find("walks"));  // lemmatised
  const std::string text = v.toJson();
  const Vocabulary back = Vocabulary::fromJson(text);
  CHECK(back.tokens() == v.tokens());
  for (int64_t i = 0; i < v.size(); ++i) CHECK(back.count(i) == v.count(i));
  CHECK(back.toJson() == text);

  using nlohmann::json;
  auto corrupt = [&](const std::function<void(json&)>& edit) {
    json j = json::parse(text);
    edit(j);
    return fromJsonError(j.dump());
  };
  CHECK_THAT(fromJsonError(text.substr(0, text.size() / 2)), Catch::Contains("not valid JSON"));
  CHECK_THAT(corrupt([](json& j) { j["format"] = "bpe"; }),
             Catch::Contains("format: expected \"xmogen-vocabulary\""));
  CHECK_THAT(corrupt([](json& j) { j["version"] = kVocabularyVersion + 1; }),
             Catch::Contains("version: 2 is not supported"));
  CHECK_THAT(corrupt([](json& j) { j["tokens"][3] = j["tokens"][4]; }),
             Catch::Contains("expected distinct entries"));
  CHECK_THAT(corrupt([](json& j) { j["tokens"][3] = "Walk"; }),
             Catch::Contains("tokens[3]: expected a non-empty lower-case string"));
  CHECK_THAT(corrupt([](json& j) { j["tokens"][0] = "<unk>"; }),
             Catch::Contains("start with \"<pad>\", \"<unk>\""));
  CHECK_THAT(corrupt([](json& j) { j["counts"].erase(j["counts"].size() - 1); }),
             Catch::Contains("counts: expected " + std::to_string(v.size()) + " entries"));
  CHECK_THAT(corrupt([](json& j) { j["counts"][5] = -1; }),
             Catch::Contains("counts[5]: expected an integer >= 0"));
  CHECK_THAT(corrupt([](json& j) { j["min_word_count"] = 1000000; }),
             Catch::Contains("below min_word_count"));
  CHECK_THAT(corrupt([](json& j) { j.erase("tokens"); }),
             Catch::Contains("tokens: expected an array"));
}
