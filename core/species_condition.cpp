#include "core/species_condition.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <set>

#include "core/text_match.h"
#include "core/wordnet_lookup.h"

namespace xmogen {

namespace {

using wordnet::NounSynset;

// The synsets the sense choice tests for, found by lemma and lexicographer file rather than by
// data-file offset so that another WordNet release still works.
struct Anchors {
  long animal = -1;   // animal%1:03:00:: (noun.Tops)
  long person = -1;   // person%1:03:00:: (noun.Tops)
  long hominid = -1;  // hominid%1:05:00:: (noun.animal)
};

long findAnchor(const char* lemma, int lex_file) {
  for (long off : wordnet::nounSenses(lemma)) {
    if (wordnet::nounSynset(off).lex_file == lex_file) return off;
  }
  throw wordnet::WordNetUnavailable(std::string("WordNet data in '") + wordnet::dictionaryDir() +
                                    "' has no noun '" + lemma +
                                    "' in the expected lexicographer file; is it WordNet 3?");
}

const Anchors& anchors() {
  // Function-local statics initialise once even under concurrent first calls; a throw leaves
  // them uninitialised so the next call retries.
  static const Anchors a = [] {
    Anchors r;
    r.animal = findAnchor("animal", 3);
    r.person = findAnchor("person", 3);
    r.hominid = findAnchor("hominid", 5);
    return r;
  }();
  return a;
}

// Longest path from the root to `offset` (root depth 1), memoised in `depth`.
int depthOf(long offset, std::map<long, int>& depth, std::set<long>& visiting) {
  if (auto it = depth.find(offset); it != depth.end()) return it->second;
  if (!visiting.insert(offset).second) return 1;  // a cycle: WordNet has none, but never loop
  int d = 1;
  for (long parent : wordnet::nounSynset(offset).hypernyms)
    d = std::max(d, 1 + depthOf(parent, depth, visiting));
  visiting.erase(offset);
  depth[offset] = d;
  return d;
}

struct Closure {
  std::map<long, int> depth;  // every synset reached, with its depth
  bool contains(long offset) const { return depth.count(offset) != 0; }
};

Closure closureOf(long leaf) {
  Closure c;
  std::set<long> visiting;
  depthOf(leaf, c.depth, visiting);
  return c;
}

HypernymChain buildChain(const std::string& name, long leaf, const Closure& closure,
                         HypernymChain::Kind kind, int sense_number, int sense_count) {
  HypernymChain chain;
  chain.name = name;
  const NounSynset leaf_synset = wordnet::nounSynset(leaf);
  // Report the name in WordNet's own capitalisation ("Labrador_retriever") when it is a word of
  // the synset; the index itself is lower case.
  for (const std::string& w : leaf_synset.words)
    if (wordnet::normaliseLemma(w) == name) chain.name = w;
  chain.kind = kind;
  chain.sense_number = sense_number;
  chain.sense_count = sense_count;
  chain.synset_words = leaf_synset.words;
  chain.sense_gloss = leaf_synset.gloss;

  // Display path: the deepest parent at each step, first in WordNet's order on ties.
  for (long at = leaf;;) {
    const NounSynset s = wordnet::nounSynset(at);
    chain.synsets_from_leaf_to_root.push_back(s.words.empty() ? "?" : s.words.front());
    long next = -1;
    int best = 0;
    for (long p : s.hypernyms) {
      const int d = closure.depth.at(p);
      if (d > best) best = d, next = p;
    }
    if (next < 0) break;
    at = next;
  }

  for (const auto& [offset, depth] : closure.depth) {
    const NounSynset s = wordnet::nounSynset(offset);
    chain.closure.push_back({s.words.empty() ? "?" : s.words.front(), s.senseKey(), depth});
  }
  const std::string leaf_key = leaf_synset.senseKey();
  std::sort(chain.closure.begin(), chain.closure.end(),
            [&](const HypernymSynset& a, const HypernymSynset& b) {
              const bool al = a.sense_key == leaf_key, bl = b.sense_key == leaf_key;
              if (al != bl) return al;
              if (a.depth != b.depth) return a.depth > b.depth;
              return a.sense_key < b.sense_key;
            });
  return chain;
}

// Spellings WordNet may use for the same collocation ("six footer" -> "six-footer"), the same
// variants the library's own getindex() tries.
std::vector<std::string> spellingVariants(const std::string& key) {
  std::vector<std::string> v{key};
  std::string hyphen = key, underscore = key, joined;
  std::replace(hyphen.begin(), hyphen.end(), '_', '-');
  std::replace(underscore.begin(), underscore.end(), '-', '_');
  for (char c : key)
    if (c != '_' && c != '-') joined += c;
  for (const std::string& s : {hyphen, underscore, joined})
    if (!s.empty() && std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
  return v;
}

struct Resolution {
  std::optional<HypernymChain> chain;
  std::string spelling;  // the variant that is a WordNet noun; empty when none is
  int sense_count = 0;
  std::string first_gloss;  // gloss of sense 1, for the "not an animal" message
};

Resolution resolve(const std::string& key) {
  Resolution r;
  const Anchors& a = anchors();
  for (const std::string& spelling : spellingVariants(key)) {
    const std::vector<long> senses = wordnet::nounSenses(spelling);
    if (senses.empty()) continue;
    r.spelling = spelling;
    r.sense_count = static_cast<int>(senses.size());
    r.first_gloss = wordnet::nounSynset(senses.front()).gloss;
    // Rule 1 of the header: the first non-hominid animal sense; rule 2: the first person sense.
    int person_sense = -1;
    Closure person_closure;
    for (size_t i = 0; i < senses.size(); ++i) {
      Closure c = closureOf(senses[i]);
      const bool hominid = c.contains(a.hominid);
      if (c.contains(a.animal) && !hominid) {
        r.chain = buildChain(spelling, senses[i], c, HypernymChain::Kind::kAnimal,
                             static_cast<int>(i) + 1, r.sense_count);
        return r;
      }
      if (person_sense < 0 && (hominid || c.contains(a.person))) {
        person_sense = static_cast<int>(i);
        person_closure = std::move(c);
      }
    }
    if (person_sense >= 0) {
      r.chain = buildChain(spelling, senses[person_sense], person_closure,
                           HypernymChain::Kind::kPerson, person_sense + 1, r.sense_count);
    }
    return r;
  }
  return r;
}

std::string comparable(std::string_view s) {
  std::string out = wordnet::normaliseLemma(s);
  std::replace(out.begin(), out.end(), '-', '_');
  return out;
}

// Distance of `name` to `candidate`, or through one word of a multi-word candidate (one more, so
// the whole-name match ranks first).
size_t candidateDistance(const std::string& name, const std::string& candidate) {
  size_t best = static_cast<size_t>(editDistance(name, candidate));
  if (candidate.find('_') == std::string::npos) return best;
  size_t start = 0;
  while (start <= candidate.size()) {
    size_t end = candidate.find('_', start);
    if (end == std::string::npos) end = candidate.size();
    if (end > start)
      best = std::min(
          best, static_cast<size_t>(editDistance(name, candidate.substr(start, end - start))) + 1);
    start = end + 1;
  }
  return best;
}

// How many edits still count as a typo, by the length of what was typed.
size_t typoBudget(size_t length) {
  if (length <= 2) return 0;
  if (length <= 4) return 1;
  if (length <= 7) return 2;
  return 3;
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

[[noreturn]] void refuse(std::string_view raw, const std::string& key, const Resolution& r,
                         const std::vector<std::string>& candidates) {
  // WordNet's own base forms first ("wolves" -> "wolf"), if they are animals or persons.
  std::vector<std::string> suggestions;
  for (const std::string& base : wordnet::baseForms(key, wordnet::PartOfSpeech::kNoun)) {
    if (resolve(base).chain) suggestions.push_back(base);
  }
  for (const std::string& s : nearMisses(key, candidates)) {
    const std::string c = comparable(s);
    if (c == comparable(key)) continue;
    if (std::none_of(suggestions.begin(), suggestions.end(),
                     [&](const std::string& t) { return comparable(t) == c; }))
      suggestions.push_back(s);
  }
  bool nearest_only = false;
  if (suggestions.empty() && !candidates.empty()) {
    // Nothing is a plausible typo; show the nearest names so the user sees what is accepted.
    std::vector<std::pair<size_t, size_t>> ranked;  // distance, index
    for (size_t i = 0; i < candidates.size(); ++i)
      ranked.emplace_back(candidateDistance(key, comparable(candidates[i])), i);
    std::stable_sort(ranked.begin(), ranked.end());
    std::set<std::string> seen;
    for (const auto& [dist, i] : ranked) {
      if (suggestions.size() == 3) break;
      if (seen.insert(comparable(candidates[i])).second) suggestions.push_back(candidates[i]);
    }
    nearest_only = true;
  }

  std::string msg = "unknown species name '" + std::string(raw) + "': ";
  UnknownSpeciesName::Reason reason;
  if (key.empty()) {
    reason = UnknownSpeciesName::Reason::kNotInWordNet;
    msg += "the name is empty";
  } else if (r.spelling.empty()) {
    reason = UnknownSpeciesName::Reason::kNotInWordNet;
    msg += "not a noun in WordNet";
    std::vector<std::string> pos;
    for (wordnet::PartOfSpeech p : wordnet::partsOfSpeech(key))
      pos.push_back(wordnet::partOfSpeechName(p));
    if (!pos.empty()) msg += " (WordNet has it only as " + joinNames(pos) + ")";
  } else {
    reason = UnknownSpeciesName::Reason::kNotAnAnimal;
    msg += "'" + r.spelling + "' is a WordNet noun, but none of its " +
           std::to_string(r.sense_count) + (r.sense_count == 1 ? " sense" : " senses") +
           " is an animal or a person (sense 1: " + r.first_gloss + ")";
  }
  if (suggestions.empty())
    msg += "; no suggestions (pass known names as candidates for near-miss suggestions)";
  else if (nearest_only)
    msg += "; nothing close, nearest known names: " + joinNames(suggestions);
  else
    msg += "; did you mean: " + joinNames(suggestions) + "?";
  throw UnknownSpeciesName(std::string(raw), reason, std::move(suggestions), msg);
}

std::uint64_t fnv1a64(std::string_view s) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// splitmix64's finaliser: FNV-1a's low bits are weak for short keys that differ only at the
// end, and the bucket comes from the low bits.
std::uint64_t mix64(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  x ^= x >> 31;
  return x;
}

std::mutex& cacheMutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, HypernymChain>& chainCache() {
  static std::map<std::string, HypernymChain> c;
  return c;
}
std::map<std::string, std::vector<float>>& vectorCache() {
  static std::map<std::string, std::vector<float>> c;
  return c;
}

}  // namespace

bool HypernymChain::contains(std::string_view lemma) const {
  return std::any_of(closure.begin(), closure.end(),
                     [&](const HypernymSynset& s) { return s.lemma == lemma; });
}

UnknownSpeciesName::UnknownSpeciesName(std::string name, Reason reason,
                                       std::vector<std::string> suggestions,
                                       const std::string& message)
    : std::runtime_error(message),
      name_(std::move(name)),
      reason_(reason),
      suggestions_(std::move(suggestions)) {}

HypernymChain animalHypernymChain(std::string_view name,
                                  const std::vector<std::string>& candidates) {
  const std::string key = wordnet::normaliseLemma(name);
  {
    std::lock_guard<std::mutex> lock(cacheMutex());
    if (auto it = chainCache().find(key); it != chainCache().end()) return it->second;
  }
  const Resolution r = key.empty() ? Resolution{} : resolve(key);
  if (!r.chain) refuse(name, key, r, candidates);
  std::lock_guard<std::mutex> lock(cacheMutex());
  return chainCache().emplace(key, *r.chain).first->second;
}

std::vector<float> conditionFromChain(const HypernymChain& chain) {
  // Each synset adds depth / 2 to kBucketsPerSynset = 4 signed buckets (a count sketch): the same
  // expected error as one bucket of weight depth, but one unlucky collision moves a cosine by a
  // quarter as much. Sums of halves of small integers are exact in float; the only rounding is
  // the final division.
  constexpr int kBucketsPerSynset = 4;
  std::vector<float> v(kSpeciesConditionDim, 0.0f);
  for (const HypernymSynset& s : chain.closure) {
    const std::uint64_t key_hash = fnv1a64(s.sense_key);
    for (int j = 0; j < kBucketsPerSynset; ++j) {
      // Weyl-sequence offsets give the four buckets independent-looking hashes of one key.
      const std::uint64_t h = mix64(key_hash + (j + 1) * 0x9e3779b97f4a7c15ull);
      const size_t bucket = static_cast<size_t>(h % kSpeciesConditionDim);
      const float sign = (h >> 63) ? -1.0f : 1.0f;
      v[bucket] += sign * 0.5f * static_cast<float>(s.depth);
    }
  }
  double norm2 = 0;
  for (float x : v) norm2 += static_cast<double>(x) * x;
  if (norm2 > 0) {
    const double norm = std::sqrt(norm2);
    for (float& x : v) x = static_cast<float>(x / norm);
  }
  return v;
}

std::vector<float> speciesCondition(std::string_view name,
                                    const std::vector<std::string>& candidates) {
  const std::string key = wordnet::normaliseLemma(name);
  {
    std::lock_guard<std::mutex> lock(cacheMutex());
    if (auto it = vectorCache().find(key); it != vectorCache().end()) return it->second;
  }
  std::vector<float> v = conditionFromChain(animalHypernymChain(name, candidates));
  std::lock_guard<std::mutex> lock(cacheMutex());
  return vectorCache().emplace(key, std::move(v)).first->second;
}

double conditionSimilarity(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size())
    throw std::invalid_argument("conditionSimilarity: vectors of size " + std::to_string(a.size()) +
                                " and " + std::to_string(b.size()));
  double dot = 0, na = 0, nb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    dot += static_cast<double>(a[i]) * b[i];
    na += static_cast<double>(a[i]) * a[i];
    nb += static_cast<double>(b[i]) * b[i];
  }
  if (na == 0 || nb == 0) return 0;
  return std::clamp(dot / std::sqrt(na * nb), -1.0, 1.0);
}

std::vector<std::string> nearMisses(std::string_view name,
                                    const std::vector<std::string>& candidates, size_t max_count) {
  const std::string key = comparable(name);
  const size_t budget = typoBudget(key.size());
  std::vector<std::pair<size_t, size_t>> ranked;  // distance, index
  for (size_t i = 0; i < candidates.size(); ++i) {
    const size_t d = candidateDistance(key, comparable(candidates[i]));
    if (d <= budget) ranked.emplace_back(d, i);
  }
  std::stable_sort(ranked.begin(), ranked.end());
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const auto& [d, i] : ranked) {
    if (out.size() == max_count) break;
    if (seen.insert(comparable(candidates[i])).second) out.push_back(candidates[i]);
  }
  return out;
}

}  // namespace xmogen
