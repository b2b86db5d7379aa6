#include "core/gloss_size_cue.h"

#include <catch2/catch.hpp>

#include "core/species_condition.h"

using namespace xmogen;

TEST_CASE("gloss size cue: size words about the animal count, about its parts do not",
          "[species]") {
  CHECK(glossSizeCue("") == 0);
  CHECK(glossSizeCue("Old World wild swine having a narrow body") == 0);
  CHECK(glossSizeCue("large ferocious bear of Eurasia") == 1);
  CHECK(glossSizeCue("small wolf native to western North America") == -1);
  // Predicative comparatives count ("but smaller with", "smaller than a wolf").
  CHECK(glossSizeCue("similar to the giraffe but smaller with much shorter neck") == -1);
  CHECK(glossSizeCue("closely related to the dog; smaller than a wolf") == -1);
  // Parts: "large antlers", "smaller ears and tusks", across adjectives, "hind legs".
  CHECK(glossSizeCue("Arctic deer with large antlers in both sexes") == 0);
  CHECK(glossSizeCue("Asian elephant having smaller ears and tusks") == 0);
  CHECK(glossSizeCue("large northern deer with enormous flattened antlers in the male") == 1);
  CHECK(glossSizeCue("marsupials having large powerful hind legs and a long thick tail") == 0);
  // Compounds: only "medium-" counts, at half weight; other compounds and case.
  CHECK(glossSizeCue("common medium-large squirrel") == 0.5);
  CHECK(glossSizeCue("pig-sized tailless rodent; long-legged") == 0);
  CHECK(glossSizeCue("LARGEST living rodent") == 1);
  // Quoted usage examples are not the definition.
  CHECK(glossSizeCue("a young child; \"a small child and a huge dog\"") == 0);
  // Clipped to +-2.
  CHECK(glossSizeCue("huge giant massive enormous beast") == kMaxGlossSizeCue);
  CHECK(glossSizeCue("tiny little small dwarf beast") == -kMaxGlossSizeCue);
}

TEST_CASE("gloss size cue: the WordNet senses of the species table", "[species]") {
  // Through the same sense choice as the condition vector (sense 1 of "tiger" is a person).
  CHECK(speciesSizeCue("okapi") == -1);           // "similar to the giraffe but smaller ..."
  CHECK(speciesSizeCue("giraffe") == 1);          // "tallest living quadruped; ... small horns"
  CHECK(speciesSizeCue("coyote") == -1);          // "small wolf ..."
  CHECK(speciesSizeCue("tiger") == 1);            // "large feline of forests ..."
  CHECK(speciesSizeCue("reindeer") == 0);         // "... with large antlers ..."
  CHECK(speciesSizeCue("Indian elephant") == 0);  // "... having smaller ears and tusks ..."
  CHECK(speciesSizeCue("capybara") == 1);         // "pig-sized ... largest living rodent"
  CHECK_THROWS_AS(speciesSizeCue("xyzzyq"), UnknownSpeciesName);
}
