// captionClip: 2-3 captions for a zoo clip, each describing the whole plan in play order. The
// names and verb phrases come from the other zoo_caption_*.cpp files; this file joins them into
// sentences. Every joiner keeps the chronology readable: "X, then Y", "X before Ying", "after
// Xing, S Ys" and "S Ys after Xing" all mean X first.
#include <algorithm>
#include <cctype>

#include "core/zoo.h"
#include "core/zoo_caption.h"

namespace xmogen {

namespace {

using caption::Name;
using caption::Pronouns;
using caption::VerbForm;

// Sentence shapes for a plan of two actions. Named so the weights below read as a table.
enum class Join2 {
  kCommaThen,     // S X, then Y.
  kAndThen,       // S X and then Y.
  kCommaAndThen,  // S X, and then Y.
  kAnd,           // S X and Y.
  kFirstThen,     // S first X, then Y.
  kBefore,        // S X before Ying.
  kAfterThat,     // S X. after that, S2 Y.
  kFollowedBy,    // S X, followed by Ying.
  kAfterLeading,  // after Xing, S Y.
  kAfterTrailing  // S Y after Xing.
};

// Sentence shapes for three actions (longer plans use kCommaList).
enum class Join3 {
  kCommaList,     // S X, Y, and then Z.
  kThenThen,      // S X, then Y, and then Z.
  kFirstFinally,  // S first X, then Y, and finally Z.
  kBefore,        // S X and Y before Zing.
  kAfterThat,     // S X. after that, S2 Y and then Z.
  kAfterLeading,  // after Xing, S Y and then Z.
  kFollowedBy     // S X, then Y, followed by Zing.
};

template <typename E>
E pickWeighted(const std::vector<std::pair<E, double>>& table, Rng& rng) {
  double total = 0;
  for (const auto& [e, w] : table) total += w;
  double u = rng.uniform() * total;
  for (const auto& [e, w] : table) {
    if (u < w) return e;
    u -= w;
  }
  return table.back().first;
}

// Lower case, single spaces, no space before a comma, one final period.
std::string tidy(const std::string& raw) {
  std::string out;
  for (char ch : raw) {
    const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (c == ' ' && (out.empty() || out.back() == ' ')) continue;
    if ((c == ',' || c == '.') && !out.empty() && out.back() == ' ') out.pop_back();
    out += c;
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == '.' || out.back() == ','))
    out.pop_back();
  return out + ".";
}

// A later mention that agrees with the first one ("a man ... after that, he ..."), preferring a
// different wording from the first.
const Name& againName(const caption::SpeciesNames& names, const Name& first, Rng& rng) {
  std::vector<const Name*> fit;
  for (const Name& n : names.again)
    if (n.gender == first.gender && n.text != first.text) fit.push_back(&n);
  if (fit.empty())
    for (const Name& n : names.again)
      if (n.gender == first.gender) fit.push_back(&n);
  if (fit.empty()) return first;
  return *fit[rng.below(static_cast<int>(fit.size()))];
}

std::string joinTwo(const std::string& s, const std::string& s2,
                    const std::vector<std::string>& ind, const std::vector<std::string>& ind2,
                    const std::vector<std::string>& ger, Rng& rng) {
  static const std::vector<std::pair<Join2, double>> kWeights = {
      {Join2::kCommaThen, 3},    {Join2::kAndThen, 3},    {Join2::kCommaAndThen, 1},
      {Join2::kAnd, 2},          {Join2::kFirstThen, 1},  {Join2::kBefore, 1.5},
      {Join2::kAfterThat, 1.5},  {Join2::kFollowedBy, 1}, {Join2::kAfterLeading, 1},
      {Join2::kAfterTrailing, 1}};
  switch (pickWeighted(kWeights, rng)) {
    case Join2::kCommaThen:
      return s + " " + ind[0] + ", then " + ind[1];
    case Join2::kAndThen:
      return s + " " + ind[0] + " and then " + ind[1];
    case Join2::kCommaAndThen:
      return s + " " + ind[0] + ", and then " + ind[1];
    case Join2::kAnd:
      return s + " " + ind[0] + " and " + ind[1];
    case Join2::kFirstThen:
      return s + " first " + ind[0] + ", then " + ind[1];
    case Join2::kBefore:
      return s + " " + ind[0] + " before " + ger[1];
    case Join2::kAfterThat:
      return s + " " + ind[0] + ". after that, " + s2 + " " + ind2[1];
    case Join2::kFollowedBy:
      return s + " " + ind[0] + ", followed by " + ger[1];
    case Join2::kAfterLeading:
      return "after " + ger[0] + ", " + s + " " + ind[1];
    case Join2::kAfterTrailing:
      return s + " " + ind[1] + " after " + ger[0];
  }
  return s + " " + ind[0] + ", then " + ind[1];
}

std::string joinThree(const std::string& s, const std::string& s2,
                      const std::vector<std::string>& ind, const std::vector<std::string>& ind2,
                      const std::vector<std::string>& ger, Rng& rng) {
  static const std::vector<std::pair<Join3, double>> kWeights = {
      {Join3::kCommaList, 2}, {Join3::kThenThen, 2},    {Join3::kFirstFinally, 1.5},
      {Join3::kBefore, 1},    {Join3::kAfterThat, 1.5}, {Join3::kAfterLeading, 1},
      {Join3::kFollowedBy, 1}};
  switch (pickWeighted(kWeights, rng)) {
    case Join3::kCommaList:
      return s + " " + ind[0] + ", " + ind[1] + ", and then " + ind[2];
    case Join3::kThenThen:
      return s + " " + ind[0] + ", then " + ind[1] + ", and then " + ind[2];
    case Join3::kFirstFinally:
      return s + " first " + ind[0] + ", then " + ind[1] + ", and finally " + ind[2];
    case Join3::kBefore:
      return s + " " + ind[0] + " and " + ind[1] + " before " + ger[2];
    case Join3::kAfterThat:
      return s + " " + ind[0] + ". after that, " + s2 + " " + ind2[1] + " and then " + ind2[2];
    case Join3::kAfterLeading:
      return "after " + ger[0] + ", " + s + " " + ind[1] + " and then " + ind[2];
    case Join3::kFollowedBy:
      return s + " " + ind[0] + ", then " + ind[1] + ", followed by " + ger[2];
  }
  return s + " " + ind[0] + ", " + ind[1] + ", and then " + ind[2];
}

std::string oneCaption(const Species& species, const caption::SpeciesNames& names,
                       const Name& first, const std::vector<ActionSpec>& plan, Rng& rng) {
  const Name& again = againName(names, first, rng);
  const Pronouns p1 = caption::pronounsFor(first.gender);
  const Pronouns p2 = caption::pronounsFor(again.gender);
  std::vector<std::string> ind, ind2, ger;
  for (size_t i = 0; i < plan.size(); ++i) {
    const std::string t = caption::actionPhrase(plan, i, species, rng);
    ind.push_back(caption::realize(t, VerbForm::kThirdPerson, p1));
    ind2.push_back(caption::realize(t, VerbForm::kThirdPerson, p2));
    ger.push_back(caption::realize(t, VerbForm::kGerund, p1));
  }
  const std::string& s = first.text;
  std::string text;
  if (plan.size() == 1) {
    text = s + " " + ind[0];
  } else if (plan.size() == 2) {
    text = joinTwo(s, again.text, ind, ind2, ger, rng);
  } else if (plan.size() == 3) {
    text = joinThree(s, again.text, ind, ind2, ger, rng);
  } else {
    text = s + " " + ind[0];
    for (size_t i = 1; i + 1 < ind.size(); ++i) text += ", then " + ind[i];
    text += ", and finally " + ind.back();
  }
  return tidy(text);
}

}  // namespace

std::vector<std::string> captionClip(const Species& species, const std::vector<ActionSpec>& plan,
                                     Rng& rng) {
  // An empty plan is not a valid clip, but a standing subject is the truthful reading of it.
  const std::vector<ActionSpec> actions =
      plan.empty() ? std::vector<ActionSpec>{ActionSpec{}} : plan;
  const caption::SpeciesNames names = caption::speciesNames(species);
  const int wanted = 2 + rng.below(2);

  // Each caption names the subject differently where the species allows it (subjects drawn
  // without replacement), and duplicates are redrawn.
  std::vector<const Name*> pool;
  for (const Name& n : names.first) pool.push_back(&n);
  std::vector<std::string> captions;
  for (int attempt = 0; attempt < 64 && static_cast<int>(captions.size()) < wanted; ++attempt) {
    if (pool.empty())
      for (const Name& n : names.first) pool.push_back(&n);
    const int k = rng.below(static_cast<int>(pool.size()));
    const Name first = *pool[k];
    pool.erase(pool.begin() + k);
    std::string c = oneCaption(species, names, first, actions, rng);
    if (std::find(captions.begin(), captions.end(), c) == captions.end())
      captions.push_back(std::move(c));
  }
  return captions;
}

}  // namespace xmogen
