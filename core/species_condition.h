// The species condition vector c (DESIGN §2): a fixed-size embedding of a species name built from
// its WordNet hypernym chain, so that a name never seen in training ("okapi", "lynx") lands near
// its relatives ("giraffe", "cat").
//
// Sense choice. A name is looked up as a WordNet noun (lower case, spaces -> underscores, so
// "Gray wolf" and "gray_wolf" are the same). Of its noun senses we take, in WordNet's order:
//  1. the first sense whose hypernyms reach `animal` (animal.n.01), unless they pass through
//     `hominid`: many animal names also have a figurative person sense, often listed first
//     (sense 1 of "tiger" is "a fierce or audacious person"), and the animal is what we mean;
//  2. otherwise the first sense that reaches `person` (person.n.01) or `hominid`. Humans are
//     conditioned as persons: "man" has both "adult male person" and the genus Homo, and only the
//     person sense keeps "man" next to "woman" and "child".
// A name with no such sense is refused with UnknownSpeciesName.
//
// The vector. Let A be the chosen synset together with all of its ancestors over every hypernym
// path (WordNet nouns may have several parents: person is both an organism and a causal agent),
// and depth(s) the length of the longest path from the root `entity` (depth 1) down to s. Then
//
//     c = normalise( sum over s in A, j in 1..4 of  depth(s) / 2 * sign_j(s) * e[bucket_j(s)] )
//
// a count sketch: each synset lands in 4 of the kSpeciesConditionDim buckets, with bucket_j and
// sign_j taken from a 64-bit FNV-1a hash (plus a splitmix64 finaliser) of the synset's sense key,
// e.g. "feline%1:05:00::" (sense keys, unlike data-file offsets, are stable across WordNet
// releases). Consequences:
//  - the cosine of two names is, up to hashing noise, the sum of depth^2 over shared ancestors
//    divided by the norms, so a specific shared ancestor (feline, depth 13) adds ~5 times more
//    than a generic one (organism, depth 6), and the leaves' own synsets (depth 9 for "man", 16
//    for "lynx") keep two different names apart;
//  - signed hashing makes collisions unbiased, and 4 buckets per synset keep any one collision
//    small; over all pairs of the species table's lemmas the hashed cosine differs from the exact
//    depth-weighted overlap by 0.049 rms (about 1/sqrt(kSpeciesConditionDim)) and 0.19 at worst
//    (2,080 pairs, WordNet 3.0);
//  - the hash is our own and the sums exact (halves of small integers) before one correctly
//    rounded sqrt and division, so the vector is bit-identical on every machine for the same
//    WordNet data.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace xmogen {

constexpr int kSpeciesConditionDim = 256;

// One synset of a hypernym closure.
struct HypernymSynset {
  std::string lemma;      // first word of the synset, WordNet spelling ("big_cat")
  std::string sense_key;  // "big_cat%1:05:00::", the identity hashed into the vector
  int depth = 0;          // longest path from `entity` (depth 1)
};

struct HypernymChain {
  enum class Kind { kAnimal, kPerson };

  std::string name;                       // the normalised name looked up ("gray_wolf")
  Kind kind = Kind::kAnimal;              // which rule of the sense choice matched
  int sense_number = 0;                   // 1-based WordNet sense number of the chosen noun sense
  int sense_count = 0;                    // how many noun senses the name has
  std::vector<std::string> synset_words;  // words of the chosen synset ("lynx", "catamount")
  std::string sense_gloss;                // its definition
  // For display: one path from the chosen synset up to `entity`, following at each step the
  // parent on the longest path (so the most specific one). First lemma of each synset.
  std::vector<std::string> synsets_from_leaf_to_root;
  // Every ancestor over all paths, leaf first then by decreasing depth: the vector's input.
  std::vector<HypernymSynset> closure;

  bool contains(std::string_view lemma) const;  // some synset of the closure has this first lemma
};

// A name that cannot condition a species, with the reason and near-miss suggestions.
class UnknownSpeciesName : public std::runtime_error {
 public:
  enum class Reason {
    kNotInWordNet,  // no noun of that spelling ("xyzzyq", "tigre")
    kNotAnAnimal,   // a noun, but none of its senses is an animal or a person ("table")
  };
  UnknownSpeciesName(std::string name, Reason reason, std::vector<std::string> suggestions,
                     const std::string& message);

  const std::string& name() const { return name_; }
  Reason reason() const { return reason_; }
  // Best first: WordNet base forms that resolve ("wolves" -> "wolf"), then candidates within a
  // typo's edit distance (nearMisses). When neither gives anything, the 3 nearest candidates
  // (the message then says "nothing close, nearest known names: ..."), so the user sees what is
  // accepted; empty only when no candidates were passed and WordNet has no base form.
  const std::vector<std::string>& suggestions() const { return suggestions_; }

 private:
  std::string name_;
  Reason reason_;
  std::vector<std::string> suggestions_;
};

// The sense and hypernym closure of `name` (rules at the top of this file). Cached per normalised
// name; thread-safe. Throws UnknownSpeciesName, whose suggestions come from WordNet's base forms
// and from `candidates` (for example the species table's ids, display names and lemmas), and
// wordnet::WordNetUnavailable when the dictionary is missing.
HypernymChain animalHypernymChain(std::string_view name,
                                  const std::vector<std::string>& candidates = {});

// The condition vector of `name`: kSpeciesConditionDim floats, unit L2 norm. Same errors as
// animalHypernymChain. Cached per normalised name; thread-safe.
std::vector<float> speciesCondition(std::string_view name,
                                    const std::vector<std::string>& candidates = {});

// The vector of an already resolved chain (what speciesCondition computes).
std::vector<float> conditionFromChain(const HypernymChain& chain);

// Cosine similarity in [-1, 1]; 0 when either vector is all zeros. Throws std::invalid_argument
// when the sizes differ.
double conditionSimilarity(const std::vector<float>& a, const std::vector<float>& b);

// Up to `max_count` entries of `candidates` within a small edit distance of `name` (optimal
// string alignment distance, case-insensitive, spaces/hyphens/underscores treated alike; a
// candidate also matches through any one of its words, so "labrador" finds "Labrador_retriever").
// Best first, ties in the candidates' order, duplicates removed.
std::vector<std::string> nearMisses(std::string_view name,
                                    const std::vector<std::string>& candidates,
                                    size_t max_count = 5);

}  // namespace xmogen
