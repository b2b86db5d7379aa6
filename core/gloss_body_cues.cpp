#include "core/gloss_body_cues.h"

#include <algorithm>
#include <cctype>
#include <initializer_list>

#include "core/skeleton.h"
#include "core/species_condition.h"

namespace xmogen {

namespace {

bool isOneOf(std::string_view word, std::initializer_list<std::string_view> words) {
  return std::find(words.begin(), words.end(), word) != words.end();
}

// +1, -1 or 0 for a word about the animal's size (or a part's, when it describes one).
int sizeSign(std::string_view w) {
  if (isOneOf(w, {"large", "larger", "largest", "big", "bigger", "biggest", "giant", "huge",
                  "massive", "tall", "taller", "tallest", "enormous", "gigantic"}))
    return 1;
  if (isOneOf(w, {"small", "smaller", "smallest", "little", "tiny", "dwarf", "pygmy", "miniature",
                  "diminutive"}))
    return -1;
  return 0;
}

// +1, -1 or 0 for a word about a part's length only.
int lengthSign(std::string_view w) {
  if (isOneOf(w, {"long", "longer", "longest"})) return 1;
  if (isOneOf(w, {"short", "shorter", "shortest"})) return -1;
  return 0;
}

bool isComparative(std::string_view w) {
  return isOneOf(w, {"larger", "bigger", "taller", "smaller", "longer", "shorter"});
}

// Words that qualify a part without being one ("hind legs").
bool isPartQualifier(std::string_view w) { return isOneOf(w, {"hind", "fore", "front"}); }

bool isBodyPart(std::string_view w) {
  return isPartQualifier(w) ||
         isOneOf(w, {"ear",     "ears",  "tusk",   "tusks",   "horn",     "horns", "antler",
                     "antlers", "leg",   "legs",   "foreleg", "forelegs", "foot",  "feet",
                     "tail",    "tails", "head",   "heads",   "neck",     "necks", "leap",
                     "leaps",   "claw",  "claws",  "coat",    "eye",      "eyes",  "mane",
                     "hump",    "teeth", "tooth",  "snout",   "paw",      "paws",  "wing",
                     "wings",   "hoof",  "hooves", "bill",    "beak",     "fins"});
}

// The cue a part word is about, or -1 for a part without one (ears, horns) and for other words.
int partCue(std::string_view w) {
  if (isOneOf(w, {"neck", "necks"})) return kCueNeck;
  if (isOneOf(w, {"leg", "legs", "foreleg", "forelegs"})) return kCueLegs;
  if (isOneOf(w, {"tail", "tails"})) return kCueTail;
  return -1;
}

// The cue of a compound's second half ("long-legged", "short-tailed"), or -1.
int compoundCue(std::string_view w) {
  if (w == "legged") return kCueLegs;
  if (w == "tailed") return kCueTail;
  if (w == "necked") return kCueNeck;
  return -1;
}

// Words and punctuation after which a size word's phrase has ended.
bool endsPhrase(std::string_view w) {
  return w == ";" || w == "," ||
         isOneOf(w, {"with", "than", "and", "of", "in", "to", "a", "an", "the", "or", "but", "that",
                     "which", "for", "from", "by", "on", "as"});
}

// Lower-case words (letters joined by hyphens) and the punctuation that ends a phrase; text
// between double quotes (WordNet's usage examples) is dropped.
std::vector<std::string> tokens(std::string_view gloss) {
  std::vector<std::string> out;
  std::string word;
  bool quoted = false;
  const auto flush = [&] {
    while (!word.empty() && word.back() == '-') word.pop_back();
    if (!word.empty()) out.push_back(word);
    word.clear();
  };
  for (char ch : gloss) {
    const unsigned char u = static_cast<unsigned char>(ch);
    if (ch == '"') {
      flush();
      quoted = !quoted;
      continue;
    }
    if (quoted) continue;
    if (std::isalpha(u)) {
      word += static_cast<char>(std::tolower(u));
    } else if (ch == '-' && !word.empty()) {
      word += '-';
    } else {
      flush();
      if (ch == ';' || ch == ',') out.emplace_back(1, ch);
    }
  }
  flush();
  return out;
}

// The part cues of the parts a word at `i` describes: the first body part among the next three
// words (before the phrase ends), then any joined to it by "and" ("neck and legs"). Returns false
// when the word describes no part (it is then about the whole animal). Parts without a cue
// (ears, antlers) still count as described.
bool describedParts(const std::vector<std::string>& t, size_t i, std::vector<int>* cues) {
  size_t j = i + 1;
  for (; j < t.size() && j <= i + 3; ++j) {
    if (endsPhrase(t[j])) return false;
    if (isBodyPart(t[j])) break;
  }
  if (j >= t.size() || j > i + 3) return false;
  for (;;) {
    // "hind legs", "fore and hind legs": qualifiers, alone or joined, lead to the part.
    while (j + 1 < t.size() &&
           (isPartQualifier(t[j]) || (t[j] == "and" && isPartQualifier(t[j + 1]))))
      ++j;
    if (const int cue = partCue(t[j]); cue >= 0) cues->push_back(cue);
    if (j + 2 < t.size() && t[j + 1] == "and" && isBodyPart(t[j + 2])) {
      j += 2;
      continue;
    }
    return true;
  }
}

// The first up-to-two words after index `from` that are not function words, stopping at one.
std::vector<std::string> nameAfter(const std::vector<std::string>& t, size_t from) {
  size_t j = from;
  while (j < t.size() && isOneOf(t[j], {"a", "an", "the", "to"})) ++j;
  std::vector<std::string> out;
  for (; j < t.size() && out.size() < 2 && !endsPhrase(t[j]); ++j)
    if (t[j] != "s") out.push_back(t[j]);  // "the giraffe's" tokenises as "giraffe", "s"
  return out;
}

}  // namespace

const char* bodyCueName(int cue) {
  switch (cue) {
    case kCueSize:
      return "size";
    case kCueNeck:
      return "neck";
    case kCueLegs:
      return "legs";
    case kCueTail:
      return "tail";
    default:
      return "?";
  }
}

bool bodyCueAppliesTo(int cue, int bone) {
  const int joint = bone + 1;
  switch (cue) {
    case kCueSize:
      return joint >= 1 && joint < kNumJoints;
    case kCueNeck:
      return joint == kNeck;
    case kCueLegs:
      return isOneOf(jointName(joint),
                     {"left_knee", "right_knee", "left_ankle", "right_ankle", "left_foot",
                      "right_foot", "left_shoulder", "right_shoulder", "left_elbow", "right_elbow",
                      "left_wrist", "right_wrist"});
    case kCueTail:
      return joint == kTail1 || joint == kTail2 || joint == kTail3;
    default:
      return false;
  }
}

std::vector<std::string> comparedAnimalWords(std::string_view gloss) {
  const std::vector<std::string> t = tokens(gloss);
  // "than X" is the comparison itself; "similar to X" and the like name it otherwise.
  for (size_t i = 0; i < t.size(); ++i)
    if (t[i] == "than") return nameAfter(t, i + 1);
  for (size_t i = 0; i < t.size(); ++i)
    if (t[i] == "resembling" ||
        ((t[i] == "similar" || t[i] == "related") && i + 1 < t.size() && t[i + 1] == "to"))
      return nameAfter(t, i + 1);
  return {};
}

BodyCues glossBodyCues(std::string_view gloss, const BodyCues* compared) {
  const std::vector<std::string> t = tokens(gloss);
  BodyCues plain{}, steps{};
  std::array<bool, kNumBodyCues> stepped{};
  const auto add = [&](int cue, double amount, bool comparative) {
    if (comparative && compared) {
      steps[cue] += amount;
      stepped[cue] = true;
    } else {
      plain[cue] += amount;
    }
  };
  std::vector<int> parts;
  for (size_t i = 0; i < t.size(); ++i) {
    std::string_view w = t[i];
    double weight = 1.0;
    if (const size_t dash = w.rfind('-'); dash != std::string_view::npos) {
      // "long-legged" and "short-tailed" are about a part; "medium-large" is half a size word;
      // "pig-sized" and other compounds say nothing here.
      const std::string_view first = w.substr(0, dash), second = w.substr(dash + 1);
      if (const int cue = compoundCue(second); cue >= 0 && lengthSign(first) != 0) {
        add(cue, lengthSign(first), isComparative(first));
        continue;
      }
      if (first != "medium") continue;
      w = second;
      weight = 0.5;
    }
    const int size = sizeSign(w), length = lengthSign(w);
    if (size == 0 && length == 0) continue;
    parts.clear();
    if (describedParts(t, i, &parts)) {
      for (int cue : parts) add(cue, (size != 0 ? size : length) * weight, isComparative(w));
    } else if (size != 0) {
      add(kCueSize, size * weight, isComparative(w));
    }
  }
  BodyCues out{};
  for (int d = 0; d < kNumBodyCues; ++d)
    out[d] = std::clamp((stepped[d] ? (*compared)[d] : 0.0) + plain[d] + steps[d], -kMaxBodyCue,
                        kMaxBodyCue);
  return out;
}

BodyCues speciesBodyCues(std::string_view name, const std::vector<std::string>& candidates) {
  const HypernymChain chain = animalHypernymChain(name, candidates);
  const std::vector<std::string> words = comparedAnimalWords(chain.sense_gloss);
  std::vector<std::string> lookups;
  if (words.size() == 2) lookups.push_back(words[0] + "_" + words[1]);
  if (!words.empty()) {
    lookups.push_back(words.back());
    if (words.back().size() > 1 && words.back().back() == 's')
      lookups.push_back(words.back().substr(0, words.back().size() - 1));
  }
  for (const std::string& lookup : lookups) {
    try {
      const HypernymChain other = animalHypernymChain(lookup);
      if (other.sense_gloss == chain.sense_gloss) break;  // the gloss names its own animal
      const BodyCues compared = glossBodyCues(other.sense_gloss);
      return glossBodyCues(chain.sense_gloss, &compared);
    } catch (const UnknownSpeciesName&) {
      // Not an animal WordNet knows ("than average"): try the next reading.
    }
  }
  return glossBodyCues(chain.sense_gloss);
}

}  // namespace xmogen
