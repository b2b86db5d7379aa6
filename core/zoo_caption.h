// Internals of the procedural zoo's caption writer (the public entry is captionClip in zoo.h).
//
// A caption is assembled from parts kept in separate files:
//  - zoo_caption_names.cpp: how the species is named ("a tiger", "the big cat", "someone") and
//    which pronouns go with each name;
//  - zoo_caption_locomotion.cpp / zoo_caption_actions.cpp: one verb phrase per ActionSpec, said
//    only from what the spec implies (turns from turn_deg, speed words from pace, counts from
//    repeats, limbs from side);
//  - zoo_caption.cpp: sequences of phrases joined in play order ("then", "before", ...);
//  - zoo_caption_grammar.cpp: articles, verb inflection, pronouns and counts.
//
// Verb phrases are templates so one phrase serves both "a dog trots" and "before trotting":
//   ^verb   a verb to inflect: third person singular ("trots") or gerund ("trotting");
//   {pos}   possessive pronoun (his / her / their / its);
//   {self}  reflexive pronoun (himself / herself / themselves / itself);
//   {subj}  subject pronoun (he / she / they / it).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/rng.h"
#include "core/species.h"
#include "core/zoo_action.h"

namespace xmogen::caption {

// Grammatical person of a name: decides the pronouns that follow it.
enum class Gender { kMale, kFemale, kNeutralPerson, kThing };

struct Pronouns {
  std::string_view subject;     // he / she / they / it
  std::string_view possessive;  // his / her / their / its
  std::string_view reflexive;   // himself / herself / themselves / itself
};
Pronouns pronounsFor(Gender gender);

// One way to name the subject, complete with its determiner ("an okapi", "someone").
struct Name {
  std::string text;
  Gender gender = Gender::kThing;
};

struct SpeciesNames {
  std::vector<Name> first;  // first mention: "a tiger", "the big cat", "someone"
  std::vector<Name> again;  // later mention, definite: "the tiger", "it", "the man"
};

// Every name is true of the species: species nouns from a table keyed by id, family nouns true of
// every member of the family, descriptors only where they hold ("a large striped cat" for the
// tiger). Unknown ids fall back to the cleaned display name, then the WordNet lemma, then the id.
SpeciesNames speciesNames(const Species& species);

// "a"/"an" by the sound of the first word: "an elephant", "a european rabbit", "a unicorn".
std::string_view indefiniteArticle(std::string_view noun_phrase);
std::string withIndefiniteArticle(std::string_view noun_phrase);

// The species' display name cut to its noun: "tiger (Bengal, male)" -> "tiger",
// "domestic dog, medium (...)" -> "domestic dog", "child ~8 years" -> "child"; lower case.
std::string cleanDisplayName(std::string_view display_name);

// What the feet at the front are called: "paws", "hooves" or "feet".
std::string_view frontFeetWord(const Species& species);
bool isHerbivore(const Species& species);
bool isHeavy(const Species& species);  // lumbering gait words fit (elephants, bears, rhinos, ...)

// The body's posture when an action starts: kSit and kLieDown leave the subject down until a
// kStandUp, and idle actions in between are said in that posture ("stays lying down", never
// "stands still").
enum class Posture { kStanding, kSitting, kLying };
Posture postureBefore(const std::vector<ActionSpec>& plan, size_t index);

// Verb phrase of plan[index] (a template as described above), in the posture it starts from.
std::string actionPhrase(const std::vector<ActionSpec>& plan, size_t index, const Species& species,
                         Rng& rng);
// Locomotion kinds (isLocomotion) and kTurnInPlace; called by actionPhrase.
std::string locomotionPhrase(const ActionSpec& action, const Species& species, Rng& rng);
std::string turnInPlacePhrase(const ActionSpec& action, const Species& species, Rng& rng);

// Heading change words. Turns under kMinTurnDeg are never mentioned; positive degrees are left.
inline constexpr double kMinTurnDeg = 45.0;
std::string_view sideWord(double turn_deg);  // "left" for turn_deg > 0, else "right"

enum class VerbForm { kThirdPerson, kGerund };
std::string inflectVerb(std::string_view lemma, VerbForm form);
// Expands ^verb markers and pronoun slots of a phrase template.
std::string realize(std::string_view phrase_template, VerbForm form, const Pronouns& pronouns);

// Counts: "once" / "twice" / "three times" / "4 times", and cardinals "two" / "4" (mostly words,
// sometimes digits, as people write them).
std::string timesWord(int n, Rng& rng);
std::string cardinal(int n, Rng& rng);

}  // namespace xmogen::caption
