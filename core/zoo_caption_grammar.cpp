// Small English grammar for captions: articles, verb inflection, pronouns and counts. Only what
// the phrase tables use; irregular forms are listed rather than guessed.
#include <array>
#include <cctype>

#include "core/zoo_caption.h"

namespace xmogen::caption {

Pronouns pronounsFor(Gender gender) {
  switch (gender) {
    case Gender::kMale:
      return {"he", "his", "himself"};
    case Gender::kFemale:
      return {"she", "her", "herself"};
    case Gender::kNeutralPerson:
      return {"they", "their", "themselves"};
    case Gender::kThing:
      break;
  }
  return {"it", "its", "itself"};
}

namespace {

bool startsWith(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}
bool endsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}
bool isVowel(char c) { return c == 'a' || c == 'e' || c == 'i' || c == 'o' || c == 'u'; }

}  // namespace

std::string_view indefiniteArticle(std::string_view noun_phrase) {
  std::string word;
  for (char c : noun_phrase) {
    if (c == ' ') break;
    word += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  if (word.empty()) return "a";
  // Letters that sound like a consonant ("a european", "a unicorn", "a one-humped") and silent
  // h ("an hour"); the rest go by the first letter.
  static constexpr std::array<std::string_view, 7> kConsonantSound = {"eu",  "uni",  "use", "one",
                                                                      "ewe", "ubiq", "u-"};
  static constexpr std::array<std::string_view, 3> kSilentH = {"hour", "honest", "heir"};
  for (std::string_view p : kSilentH)
    if (startsWith(word, p)) return "an";
  for (std::string_view p : kConsonantSound)
    if (startsWith(word, p)) return "a";
  if (std::isdigit(static_cast<unsigned char>(word[0]))) {
    // Numbers that start with a vowel sound: 8, 11, 18, 80, 800...
    return (word[0] == '8' || startsWith(word, "11") || startsWith(word, "18")) ? "an" : "a";
  }
  return isVowel(word[0]) ? "an" : "a";
}

std::string withIndefiniteArticle(std::string_view noun_phrase) {
  return std::string(indefiniteArticle(noun_phrase)) + " " + std::string(noun_phrase);
}

std::string_view sideWord(double turn_deg) { return turn_deg > 0 ? "left" : "right"; }

std::string inflectVerb(std::string_view lemma, VerbForm form) {
  const std::string v(lemma);
  if (v.empty()) return v;
  if (form == VerbForm::kThirdPerson) {
    if (v == "have") return "has";
    if (v == "be") return "is";
    if (endsWith(v, "s") || endsWith(v, "sh") || endsWith(v, "ch") || endsWith(v, "x") ||
        endsWith(v, "z") || v == "go" || v == "do")
      return v + "es";
    if (v.size() > 1 && v.back() == 'y' && !isVowel(v[v.size() - 2]))
      return v.substr(0, v.size() - 1) + "ies";
    return v + "s";
  }
  // Gerund. Short verbs stressed on a final consonant-vowel-consonant double it ("trotting");
  // listed, because "gallop" or "canter" (stress on the first syllable) do not.
  static constexpr std::array<std::string_view, 19> kDoubling = {
      "trot", "jog",  "sit", "hop",  "skip", "step", "run", "stop", "clap", "squat",
      "drop", "plop", "bob", "spin", "get",  "put",  "set", "dip",  "jab"};
  for (std::string_view d : kDoubling)
    if (v == d || (d == "step" && endsWith(v, "step"))) return v + v.back() + "ing";
  if (v == "be") return "being";
  if (endsWith(v, "ie")) return v.substr(0, v.size() - 2) + "ying";
  if (v.back() == 'e' && !endsWith(v, "ee") && !endsWith(v, "ye") && !endsWith(v, "oe"))
    return v.substr(0, v.size() - 1) + "ing";
  return v + "ing";
}

std::string realize(std::string_view tmpl, VerbForm form, const Pronouns& pronouns) {
  std::string out;
  out.reserve(tmpl.size() + 16);
  size_t i = 0;
  while (i < tmpl.size()) {
    const char c = tmpl[i];
    if (c == '^') {
      size_t j = i + 1;
      while (j < tmpl.size() &&
             (std::isalpha(static_cast<unsigned char>(tmpl[j])) || tmpl[j] == '-'))
        ++j;
      out += inflectVerb(tmpl.substr(i + 1, j - i - 1), form);
      i = j;
    } else if (c == '{') {
      const size_t close = tmpl.find('}', i);
      const std::string_view slot = tmpl.substr(i + 1, close - i - 1);
      if (slot == "pos")
        out += pronouns.possessive;
      else if (slot == "self")
        out += pronouns.reflexive;
      else if (slot == "subj")
        out += pronouns.subject;
      i = close == std::string_view::npos ? tmpl.size() : close + 1;
    } else {
      out += c;
      ++i;
    }
  }
  return out;
}

namespace {
constexpr std::array<std::string_view, 11> kNumberWords = {
    "zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten"};
}

std::string cardinal(int n, Rng& rng) {
  // Mostly words as people write them, sometimes digits ("4 jumping jacks"), as in HumanML3D.
  if (n >= 0 && n <= 10 && !rng.chance(0.3)) return std::string(kNumberWords[n]);
  return std::to_string(n);
}

std::string timesWord(int n, Rng& rng) {
  if (n == 1) return "once";
  if (n == 2) return rng.chance(0.8) ? "twice" : cardinal(2, rng) + " times";
  return cardinal(n, rng) + " times";
}

}  // namespace xmogen::caption
