#include "models/vocabulary.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/dataset.h"
#include "models/tokenizer.h"

namespace xmogen {

namespace {

using nlohmann::json;

[[noreturn]] void refuse(const std::string& field, const std::string& problem) {
  throw std::runtime_error("vocabulary: " + field + ": " + problem);
}

bool isNormalisedToken(const std::string& t) {
  if (t.empty()) return false;
  for (unsigned char c : t)
    if (std::isspace(c) || std::isupper(c) || c < 0x20) return false;
  return true;
}

}  // namespace

Vocabulary::Vocabulary() : tokens_{kPadToken, kUnkToken}, counts_{0, 0} { index(); }

void Vocabulary::index() {
  ids_.clear();
  for (size_t i = 0; i < tokens_.size(); ++i) ids_.emplace(tokens_[i], static_cast<int64_t>(i));
}

Vocabulary Vocabulary::build(const std::vector<std::string>& captions, int min_word_count) {
  if (min_word_count < 1)
    throw std::invalid_argument("vocabulary: min_word_count must be >= 1, got " +
                                std::to_string(min_word_count));
  std::map<std::string, int64_t> counts;
  for (const std::string& caption : captions)
    for (const std::string& lemma : captionLemmas(caption)) ++counts[lemma];
  return fromCounts(counts, min_word_count);
}

Vocabulary Vocabulary::fromCounts(const std::map<std::string, int64_t>& counts,
                                  int min_word_count) {
  if (min_word_count < 1)
    throw std::invalid_argument("vocabulary: min_word_count must be >= 1, got " +
                                std::to_string(min_word_count));
  // Most frequent first, ties alphabetical (std::map iterates alphabetically, stable_sort keeps
  // that order among equals): the ids depend only on the captions.
  std::vector<std::pair<std::string, int64_t>> words(counts.begin(), counts.end());
  std::stable_sort(words.begin(), words.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  Vocabulary v;
  v.min_word_count_ = min_word_count;
  for (const auto& [word, n] : words) {
    // A caption word can never collide with the special tokens ('<' is split off as
    // punctuation), but the guard keeps the id layout safe if splitting ever changes.
    if (n < min_word_count || word == kPadToken || word == kUnkToken) continue;
    v.tokens_.push_back(word);
    v.counts_.push_back(n);
  }
  v.index();
  return v;
}

std::string Vocabulary::toJson() const {
  json j;
  j["format"] = "xmogen-vocabulary";
  j["version"] = kVocabularyVersion;
  j["min_word_count"] = min_word_count_;
  j["tokens"] = tokens_;
  j["counts"] = counts_;
  return j.dump();
}

Vocabulary Vocabulary::fromJson(const std::string& text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    refuse("document", std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) refuse("document", "expected a JSON object");
  if (!j.contains("format") || j["format"] != "xmogen-vocabulary")
    refuse("format", "expected \"xmogen-vocabulary\"");
  if (!j.contains("version") || !j["version"].is_number_integer())
    refuse("version", "expected an integer");
  const int64_t version = j["version"].get<int64_t>();
  if (version < 1 || version > kVocabularyVersion)
    refuse("version", std::to_string(version) + " is not supported (this build reads 1.." +
                          std::to_string(kVocabularyVersion) + ")");
  if (!j.contains("min_word_count") || !j["min_word_count"].is_number_integer() ||
      j["min_word_count"].get<int64_t>() < 1)
    refuse("min_word_count", "expected a positive integer");
  if (!j.contains("tokens") || !j["tokens"].is_array()) refuse("tokens", "expected an array");
  if (!j.contains("counts") || !j["counts"].is_array()) refuse("counts", "expected an array");
  const json& tokens = j["tokens"];
  const json& counts = j["counts"];
  if (tokens.size() != counts.size())
    refuse("counts", "expected " + std::to_string(tokens.size()) +
                         " entries (one per token), got " + std::to_string(counts.size()));
  if (tokens.size() < static_cast<size_t>(kNumSpecial) || tokens[0] != kPadToken ||
      tokens[1] != kUnkToken)
    refuse("tokens", "expected to start with \"<pad>\", \"<unk>\"");

  Vocabulary v;
  v.min_word_count_ = j["min_word_count"].get<int>();
  v.tokens_.clear();
  v.counts_.clear();
  for (size_t i = 0; i < tokens.size(); ++i) {
    const std::string where = "[" + std::to_string(i) + "]";
    if (!tokens[i].is_string() || !isNormalisedToken(tokens[i].get<std::string>()))
      refuse("tokens" + where, "expected a non-empty lower-case string without whitespace");
    if (!counts[i].is_number_integer() || counts[i].get<int64_t>() < 0)
      refuse("counts" + where, "expected an integer >= 0");
    const int64_t n = counts[i].get<int64_t>();
    if (static_cast<int64_t>(i) >= kNumSpecial && n < v.min_word_count_)
      refuse("counts" + where, "is " + std::to_string(n) + ", below min_word_count " +
                                   std::to_string(v.min_word_count_));
    v.tokens_.push_back(tokens[i].get<std::string>());
    v.counts_.push_back(n);
  }
  v.index();
  if (v.ids_.size() != v.tokens_.size()) refuse("tokens", "expected distinct entries");
  return v;
}

std::optional<int64_t> Vocabulary::find(const std::string& lemma) const {
  const auto it = ids_.find(lemma);
  if (it == ids_.end()) return std::nullopt;
  return it->second;
}

const std::string& Vocabulary::token(int64_t id) const {
  if (id < 0 || id >= size())
    throw std::out_of_range("vocabulary: id " + std::to_string(id) + " outside [0, " +
                            std::to_string(size()) + ")");
  return tokens_[static_cast<size_t>(id)];
}

int64_t Vocabulary::count(int64_t id) const {
  token(id);  // range check
  return counts_[static_cast<size_t>(id)];
}

std::vector<std::string> splitCaptions(const Dataset& dataset, const std::string& split) {
  const std::vector<std::string>& ids = dataset.split(split);
  if (ids.empty())
    throw std::runtime_error(dataset.dir().string() + ": split '" + split +
                             "' is missing or empty; the vocabulary needs its captions");
  std::vector<std::string> out;
  for (const std::string& id : ids)
    for (const Caption& c : dataset.readCaptions(id)) out.push_back(c.text);
  return out;
}

Vocabulary buildVocabulary(const Dataset& dataset, int min_word_count) {
  std::map<std::string, int64_t> counts;
  size_t captions = 0;
  for (const std::string& id : dataset.split("train")) {
    for (const Caption& c : dataset.readCaptions(id)) {
      try {
        for (const std::string& lemma : captionLemmas(c.text)) ++counts[lemma];
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(dataset.dir().string() + ": texts/" + id + ".txt: " + e.what());
      }
      ++captions;
    }
  }
  if (captions == 0)
    throw std::runtime_error(dataset.dir().string() +
                             ": the train split has no captions to build a vocabulary from");
  return Vocabulary::fromCounts(counts, min_word_count);
}

}  // namespace xmogen
