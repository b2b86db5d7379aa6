// The size cue of a species name: what its WordNet definition says about how big the animal is
// against its relatives ("similar to the giraffe but smaller", "small wolf native to western
// North America", "largest living rodent").
//
// Why: the CGAE's prior for a name never trained on blends the bone lengths of its WordNet
// relatives (models/cgae.h), and the hypernym chain says who the relatives are but not that the
// okapi is half the giraffe's height or the black bear smaller than the brown bear. Overall size
// dominates a bone-length error in metres, and WordNet's glosses state it in plain words for many
// animals. The CGAE shifts a new name's log-lengths by alpha * (its cue - its relatives' cue),
// with alpha chosen by leave-one-species-out over the training species only.
//
// The cue: +1 for each size word of the "large" kind (large, big, giant, huge, massive, tall,
// enormous, gigantic and their comparatives and superlatives), -1 for the "small" kind (small,
// little, tiny, dwarf, pygmy, miniature, diminutive, ...), 0.5 for a "medium-" compound
// ("medium-large"), summed and clipped to [-2, 2]. A size word describes the animal only when it
// does not describe one of its parts: it is skipped when one of the next three words, before a
// function word or punctuation, is a body part ("large antlers", "smaller ears and tusks",
// "enormous flattened antlers", "large powerful hind legs"). Other compounds ("pig-sized",
// "long-legged") and quoted usage examples are ignored. Case-insensitive; ASCII words only.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace xmogen {

constexpr double kMaxGlossSizeCue = 2.0;

// The cue of one gloss (rules above). 0 for a gloss with no size words.
double glossSizeCue(std::string_view gloss);

// The cue of the gloss of the WordNet sense that conditions `name` (core/species_condition.h:
// same sense choice, same errors, same candidates for suggestions).
double speciesSizeCue(std::string_view name, const std::vector<std::string>& candidates = {});

}  // namespace xmogen
