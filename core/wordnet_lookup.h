// A thin, thread-safe wrapper over Debian's WordNet C library (libwordnet, data in wordnet-base).
//
// The C library keeps global state (open FILE*s, static result buffers, a strtok-like morphstr),
// so every call here takes one process-wide mutex. The dictionary is opened once, on first use,
// from the folder the library itself searches: $WNSEARCHDIR, else $WNHOME/dict, else the compiled
// default /usr/share/wordnet. A failed open is not remembered: the next call tries again, so a
// caller that fixes the environment can retry.
//
// Only what the species condition and the caption tokenizer need is exposed: noun senses of a
// lemma, noun synsets with their hypernym pointers, morphological base forms, the parts of speech a
// word has, and the synonyms and hypernym lemmas of a word in any part of speech.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace xmogen::wordnet {

// The dictionary files could not be opened; the message names the folder that was searched.
struct WordNetUnavailable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class PartOfSpeech { kNoun = 1, kVerb = 2, kAdjective = 3, kAdverb = 4 };
const char* partOfSpeechName(PartOfSpeech pos);  // "noun", "verb", "adjective", "adverb"

// One noun synset as read from data.noun. Offsets are byte positions in that file, so they are
// only meaningful for one WordNet release; senseKey() is the release-stable identifier.
struct NounSynset {
  long offset = 0;                 // position in data.noun
  int lex_file = 0;                // lexicographer file number (5 = noun.animal, 18 = noun.person)
  std::vector<std::string> words;  // lemmas of the synset, WordNet spelling ("Thomson's_gazelle")
  int first_lex_id = 0;            // lex_id of words[0]
  std::string gloss;               // definition and examples, without the outer parentheses
  std::vector<long> hypernyms;     // offsets of hypernym and instance-hypernym noun synsets

  // Sense key of the synset's first word, e.g. "feline%1:05:00::". Sense keys are built from the
  // lemma, lexicographer file and lex_id, which WordNet keeps stable across releases.
  std::string senseKey() const;
};

// Lower-cases and turns spaces into underscores, the form of WordNet's index files
// ("Gray Wolf" -> "gray_wolf"); trims surrounding whitespace.
std::string normaliseLemma(std::string_view word);

// Offsets of the noun senses of `lemma` in WordNet's order (most frequent first); empty when the
// lemma is not a noun. `lemma` is normalised first.
std::vector<long> nounSenses(std::string_view lemma);

// The noun synset at `offset` (memoised: synsets never change while the process runs). Throws
// std::runtime_error when there is no synset there.
NounSynset nounSynset(long offset);

// WordNet's morphological base forms of `word` for `pos` ("wolves" -> "wolf"), via morphstr.
// Empty when the word has no inflected form in WordNet (including when it is already a base form).
std::vector<std::string> baseForms(std::string_view word, PartOfSpeech pos);

// Every part of speech for which `word` is in WordNet's index.
std::vector<PartOfSpeech> partsOfSpeech(std::string_view word);

// How many senses `lemma` has as `pos` (0 when it is not in WordNet as `pos`). WordNet orders
// senses by frequency but does not ship counts here; the number of senses is a usable stand-in
// for how common a lemma is ("swing" has many verb senses, "swinge" two).
int senseCount(std::string_view lemma, PartOfSpeech pos);

// The other words of every synset of `lemma` as `pos`, sense by sense in WordNet's order (most
// frequent sense first), each once, lower-cased, WordNet spelling (multi-word lemmas keep their
// underscores: "walk_around"). Empty when the lemma is not in WordNet as `pos`.
std::vector<std::string> synonyms(std::string_view lemma, PartOfSpeech pos);

// The words of the synsets one step more general than each sense of `lemma` as `pos`, sense by
// sense, each once, lower-cased: hypernyms for nouns and verbs ("stroll" -> "walk"), the head of
// the similar-to cluster for adjective satellites; adverbs have none. Empty when not in WordNet.
std::vector<std::string> hypernymLemmas(std::string_view lemma, PartOfSpeech pos);

// The folder the library searches for its files (see the top of this file).
std::string dictionaryDir();

// True once the dictionary has been opened successfully in this process.
bool isOpen();

}  // namespace xmogen::wordnet
