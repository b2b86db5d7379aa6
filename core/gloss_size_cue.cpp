#include "core/gloss_size_cue.h"

#include <algorithm>
#include <array>
#include <cctype>

#include "core/species_condition.h"

namespace xmogen {

namespace {

bool isOneOf(std::string_view word, std::initializer_list<std::string_view> words) {
  return std::find(words.begin(), words.end(), word) != words.end();
}

// +1, -1 or 0 for a single word.
int sizeSign(std::string_view w) {
  if (isOneOf(w, {"large", "larger", "largest", "big", "bigger", "biggest", "giant", "huge",
                  "massive", "tall", "taller", "tallest", "enormous", "gigantic"}))
    return 1;
  if (isOneOf(w, {"small", "smaller", "smallest", "little", "tiny", "dwarf", "pygmy", "miniature",
                  "diminutive"}))
    return -1;
  return 0;
}

bool isBodyPart(std::string_view w) {
  return isOneOf(w, {"ear",   "ears", "tusk",  "tusks", "horn",   "horns", "antler", "antlers",
                     "leg",   "legs", "hind",  "foot",  "feet",   "tail",  "tails",  "head",
                     "heads", "neck", "necks", "leap",  "leaps",  "claw",  "claws",  "coat",
                     "eye",   "eyes", "mane",  "hump",  "teeth",  "tooth", "snout",  "paw",
                     "paws",  "wing", "wings", "hoof",  "hooves", "bill",  "beak",   "fins"});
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

}  // namespace

double glossSizeCue(std::string_view gloss) {
  const std::vector<std::string> t = tokens(gloss);
  double cue = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    std::string_view w = t[i];
    double weight = 1.0;
    if (const size_t dash = w.rfind('-'); dash != std::string_view::npos) {
      // "medium-large" is half a size word; "pig-sized", "long-legged" are not size words.
      if (w.substr(0, dash) != "medium") continue;
      w = w.substr(dash + 1);
      weight = 0.5;
    }
    const int sign = sizeSign(w);
    if (sign == 0) continue;
    bool describes_part = false;
    for (size_t j = i + 1; j < t.size() && j <= i + 3; ++j) {
      if (endsPhrase(t[j])) break;
      if (isBodyPart(t[j])) {
        describes_part = true;
        break;
      }
    }
    if (!describes_part) cue += sign * weight;
  }
  return std::clamp(cue, -kMaxGlossSizeCue, kMaxGlossSizeCue);
}

double speciesSizeCue(std::string_view name, const std::vector<std::string>& candidates) {
  return glossSizeCue(animalHypernymChain(name, candidates).sense_gloss);
}

}  // namespace xmogen
