// The word vocabulary of the text encoder (DESIGN §4), built from the training captions and
// stored in bundle manifests as JSON.
//
// Ids: 0 = <pad>, 1 = <unk>, then the lemmas, most frequent first (ties alphabetical), so the same
// captions always give the same ids. There is no [CLS] entry: the encoder owns a learned sentence
// token of its own, so ids line up one to one with the caption's words.
//
// Validity rules (fromJson refuses anything else with std::runtime_error "vocabulary: <field>:
// <problem>"):
//  1. "format" is "xmogen-vocabulary" and "version" an integer in [1, kVocabularyVersion];
//  2. "tokens" is an array of distinct, non-empty strings without whitespace or upper-case ASCII,
//     starting with "<pad>", "<unk>";
//  3. "counts" is an array of integers >= 0 of the same length (0 for the special tokens), and
//     every word's count is >= "min_word_count" (a positive integer).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace xmogen {

class Dataset;

constexpr int kVocabularyVersion = 1;

class Vocabulary {
 public:
  static constexpr int64_t kPad = 0;
  static constexpr int64_t kUnk = 1;
  static constexpr int64_t kNumSpecial = 2;
  static constexpr const char* kPadToken = "<pad>";
  static constexpr const char* kUnkToken = "<unk>";

  // Only the special tokens.
  Vocabulary();

  // Every caption's words are lemmatised (tokenizer.h) and counted; lemmas seen fewer than
  // min_word_count times are left out (they will map to a synonym or <unk>). Throws
  // std::invalid_argument for a bad caption (tokenizer.h rules) or min_word_count < 1.
  static Vocabulary build(const std::vector<std::string>& captions, int min_word_count);
  // The same from lemma counts already made (lemma -> occurrences).
  static Vocabulary fromCounts(const std::map<std::string, int64_t>& counts, int min_word_count);

  std::string toJson() const;
  static Vocabulary fromJson(const std::string& text);

  int64_t size() const { return static_cast<int64_t>(tokens_.size()); }
  std::optional<int64_t> find(const std::string& lemma) const;
  // Requires 0 <= id < size() (std::out_of_range otherwise).
  const std::string& token(int64_t id) const;
  int64_t count(int64_t id) const;
  int minWordCount() const { return min_word_count_; }
  const std::vector<std::string>& tokens() const { return tokens_; }

 private:
  void index();
  std::vector<std::string> tokens_;
  std::vector<int64_t> counts_;
  int min_word_count_ = 1;
  std::unordered_map<std::string, int64_t> ids_;
};

// The captions of every clip of a split, in the split file's order (captions within a clip in
// file order). Throws std::runtime_error naming the split when it is missing or empty.
std::vector<std::string> splitCaptions(const Dataset& dataset, const std::string& split);

// Vocabulary::build over splitCaptions(dataset, "train"). A bad caption is reported with the
// clip id it came from.
Vocabulary buildVocabulary(const Dataset& dataset, int min_word_count);

}  // namespace xmogen
