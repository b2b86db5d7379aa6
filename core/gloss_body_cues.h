// The body cues of a species name: what its WordNet definition says about how big the animal is
// and how long its neck, legs and tail are ("similar to the giraffe but smaller with much shorter
// neck", "cheetah: long-legged spotted cat", "small wolf native to western North America").
//
// Why: the CGAE's prior for a name never trained on blends the bone lengths of its WordNet
// relatives (models/cgae.h), and the hypernym chain says who the relatives are but not that the
// okapi is half the giraffe's height with a fraction of its neck, or the black bear smaller than
// the brown bear. WordNet's glosses say it in plain words for many animals. The CGAE shifts a new
// name's log-lengths by alpha_d * (its cue d - its relatives' cue d) for each cue d on the bones
// that cue is about (bodyCueAppliesTo), with each alpha chosen by leave-one-species-out over the
// training species only.
//
// Reading a gloss (lower-cased, ASCII words; quoted usage examples dropped):
//  - Size: +1 for each word of the "large" kind (large, big, giant, huge, massive, tall, enormous,
//    gigantic and their comparatives and superlatives), -1 for the "small" kind (small, little,
//    tiny, dwarf, pygmy, miniature, diminutive, ...), 0.5 for a "medium-" compound
//    ("medium-large"). A size word that describes a part of the body is not about the animal's
//    size: it is skipped when one of the next three words, before a function word or punctuation,
//    is a body part ("large antlers", "smaller ears and tusks", "enormous flattened antlers").
//  - Neck, legs, tail: a length word (long, short and their comparatives and superlatives) or a
//    size word that describes that part ("very long neck and legs", "large powerful hind legs",
//    "a long thick tail") adds +1 / -1 to it, as does a compound ("long-legged", "short-tailed",
//    "long-necked"). Parts joined by "and" share the word. Other parts (ears, horns, antlers)
//    carry no cue.
//  - Comparatives against a named animal: a gloss that names the animal it compares itself to
//    ("similar to the giraffe but smaller", "smaller ... than the brown bear", "related to camels
//    but smaller") states its cue relative to that animal, so a comparative word there means one
//    step from that animal's cue: the okapi's size is the giraffe's (+1) minus 1, its neck the
//    giraffe's "very long neck" (+1) minus 1. Without a named animal (or with one WordNet does not
//    know) a comparative counts like its plain word.
// Each cue is summed and clipped to [-2, 2]. Only the sense's own gloss is read, not its
// hypernyms': reading a silent gloss's parent ("lynx: short-tailed wildcats" for "common lynx:
// of northern Eurasia") was worse by leave-one-species-out on the training species
// (docs/RESULTS.md).
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace xmogen {

enum BodyCue { kCueSize, kCueNeck, kCueLegs, kCueTail, kNumBodyCues };
using BodyCues = std::array<double, kNumBodyCues>;

constexpr double kMaxBodyCue = 2.0;

// "size", "neck", "legs", "tail".
const char* bodyCueName(int cue);

// Whether cue `cue` is about bone `bone` (0-based, the bone ending at joint bone + 1): size about
// every bone, neck about the neck bone, legs about the bones below the hips and the collars (both
// pairs, or a biped's legs and arms), tail about the three tail bones.
bool bodyCueAppliesTo(int cue, int bone);

// The words of the animal a gloss compares itself to ("the giraffe" -> {"giraffe"}, "than the
// brown bear" -> {"brown", "bear"}, "related to camels" -> {"camels"}): up to two words after
// "than", "similar to", "related to" or "resembling", before the next function word or
// punctuation. Empty when the gloss names none.
std::vector<std::string> comparedAnimalWords(std::string_view gloss);

// The cues of one gloss (rules above). `compared`: the cues of the animal it compares itself to
// (nullptr: comparatives count like their plain words).
BodyCues glossBodyCues(std::string_view gloss, const BodyCues* compared = nullptr);

// The cues of the WordNet sense that conditions `name` (core/species_condition.h: same sense
// choice, same errors, same candidates for suggestions). The compared animal is looked up in
// WordNet (the two words joined, then the last word, then that word without a plural "s") and
// its own gloss read without comparatives.
BodyCues speciesBodyCues(std::string_view name, const std::vector<std::string>& candidates = {});

}  // namespace xmogen
