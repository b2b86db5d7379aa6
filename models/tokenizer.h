// Captions -> word ids for the text encoder (DESIGN §4 "Text encoder").
//
// A caption goes through three steps:
//  1. splitCaptionWords: checked (see the validity rules below), lower-cased (ASCII), split at
//     whitespace, ASCII punctuation split off as one-character tokens ("forward," -> "forward",
//     ","), a possessive "'s" split off ("dog's" -> "dog", "'s");
//  2. lemmatiseWord: WordNet's base form ("walks" -> "walk", "running" -> "run", "wolves" ->
//     "wolf"), so the vocabulary counts one entry per lemma;
//  3. Tokenizer::resolve: the lemma's id when it is in the vocabulary; else the id of an
//     in-vocabulary WordNet synonym (same synset) or hypernym lemma ("strolls" -> "stroll"
//     unknown -> "walk"); else <unk>.
//
// Validity rules of a caption (std::invalid_argument naming the rule otherwise):
//  1. at most kMaxCaptionBytes bytes (a 10,000-character paste is refused, not silently cut);
//  2. valid UTF-8 (no overlong forms, surrogates or code points above U+10FFFF);
//  3. at least one non-whitespace character.
// Captions with more than max_words words are cut to their first max_words (documented
// truncation: every training caption of the shipped datasets fits in the shipped configs).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "models/vocabulary.h"

namespace xmogen {

constexpr size_t kMaxCaptionBytes = 2000;

// Steps 1 and 2 above. Both are pure functions of their input (and of the WordNet release).
std::vector<std::string> splitCaptionWords(const std::string& caption);
std::string lemmatiseWord(const std::string& word);
// splitCaptionWords then lemmatiseWord on every word.
std::vector<std::string> captionLemmas(const std::string& caption);

// How one word found its id.
struct WordResolution {
  enum class Kind { kExact, kSynonym, kHypernym, kUnknown };
  std::string lemma;  // the word's lemma (step 2)
  std::string token;  // the vocabulary entry it maps to ("<unk>" when none)
  int64_t id = Vocabulary::kUnk;
  Kind kind = Kind::kUnknown;
};

// A batch of tokenized captions, padded on the right.
struct TokenizedBatch {
  torch::Tensor ids;      // (B, L) int64; padding positions hold Vocabulary::kPad
  torch::Tensor padding;  // (B, L) bool; true at padding (PyTorch's key_padding_mask convention)
};

// Thread-safe: resolutions are memoised in a cache behind a mutex, shared by copies (they hold
// the same vocabulary, so the cached answers stay valid).
class Tokenizer {
 public:
  // Requires max_words >= 1 (std::invalid_argument otherwise).
  Tokenizer(Vocabulary vocabulary, int max_words);

  WordResolution resolve(const std::string& surface_word) const;
  // Ids of the caption's words, cut to max_words. Throws std::invalid_argument (rules above).
  std::vector<int64_t> encode(const std::string& caption) const;
  // L = the longest caption in the batch, or pad_to when larger. Requires a non-empty batch.
  TokenizedBatch encodeBatch(const std::vector<std::string>& captions, int pad_to = 0) const;

  const Vocabulary& vocabulary() const { return vocabulary_; }
  int maxWords() const { return max_words_; }

 private:
  struct Cache;
  Vocabulary vocabulary_;
  int max_words_;
  std::shared_ptr<Cache> cache_;
};

}  // namespace xmogen
