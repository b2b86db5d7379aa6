#include "core/gloss_body_cues.h"

#include <catch2/catch.hpp>

#include "core/skeleton.h"
#include "core/species_condition.h"

using namespace xmogen;

namespace {

BodyCues cues(double size, double neck = 0, double legs = 0, double tail = 0) {
  return {size, neck, legs, tail};
}

}  // namespace

TEST_CASE("gloss body cues: size words about the animal count for its size, about its parts not",
          "[species]") {
  CHECK(glossBodyCues("") == cues(0));
  CHECK(glossBodyCues("Old World wild swine having a narrow body") == cues(0));
  CHECK(glossBodyCues("large ferocious bear of Eurasia") == cues(1));
  CHECK(glossBodyCues("small wolf native to western North America") == cues(-1));
  CHECK(glossBodyCues("closely related to the dog; smaller than a wolf") == cues(-1));
  // Parts without a cue of their own carry nothing.
  CHECK(glossBodyCues("Arctic deer with large antlers in both sexes") == cues(0));
  CHECK(glossBodyCues("Asian elephant having smaller ears and tusks") == cues(0));
  CHECK(glossBodyCues("large northern deer with enormous flattened antlers in the male") ==
        cues(1));
  CHECK(glossBodyCues("common medium-large squirrel") == cues(0.5));
  CHECK(glossBodyCues("pig-sized tailless rodent") == cues(0));
  CHECK(glossBodyCues("LARGEST living rodent") == cues(1));
  // Quoted usage examples are not the definition.
  CHECK(glossBodyCues("a young child; \"a small child and a huge dog\"") == cues(0));
  CHECK(glossBodyCues("huge giant massive enormous beast") == cues(kMaxBodyCue));
  CHECK(glossBodyCues("tiny little small dwarf beast") == cues(-kMaxBodyCue));
  // A length word that describes nothing is no size word ("short black coat" is about the coat,
  // "short" alone about nothing here).
  CHECK(glossBodyCues("breed having a short black or golden-brown coat") == cues(0));
}

TEST_CASE("gloss body cues: neck, legs and tail from length and size words and compounds",
          "[species]") {
  CHECK(glossBodyCues("tallest living quadruped; having a spotted coat and small horns and very "
                      "long neck and legs") == cues(1, 1, 1, 0));
  CHECK(glossBodyCues("long-legged spotted cat of Africa") == cues(0, 0, 1, 0));
  CHECK(glossBodyCues("short-tailed wildcats with usually tufted ears") == cues(0, 0, 0, -1));
  CHECK(glossBodyCues("marsupials having large powerful hind legs and a long thick tail") ==
        cues(0, 0, 1, 1));
  CHECK(glossBodyCues("stout-bodied short-legged omnivorous animals") == cues(0, 0, -1, 0));
  CHECK(glossBodyCues("deer with long fore and hind legs") == cues(0, 0, 1, 0));
  CHECK(glossBodyCues("rodent with a medium-long tail") == cues(0, 0, 0, 0.5));
  CHECK(glossBodyCues("a short-necked long-necked beast") == cues(0, 0, 0, 0));
  CHECK(glossBodyCues("antelope having a head with horns like an ox and a long tufted tail") ==
        cues(0, 0, 0, 1));
}

TEST_CASE("gloss body cues: a comparative against a named animal is one step from its cue",
          "[species]") {
  const char* okapi =
      "similar to the giraffe but smaller with much shorter neck and stripe on "
      "the legs";
  CHECK(comparedAnimalWords(okapi) == std::vector<std::string>{"giraffe"});
  CHECK(comparedAnimalWords("smaller and less ferocious than the brown bear") ==
        std::vector<std::string>{"brown", "bear"});
  // "than" is the comparison even where a relative is named first.
  CHECK(comparedAnimalWords("closely related to the dog; smaller than a wolf") ==
        std::vector<std::string>{"wolf"});
  CHECK(comparedAnimalWords("related to camels but smaller and lacking a hump") ==
        std::vector<std::string>{"camels"});
  CHECK(comparedAnimalWords("large feline of forests in most of Asia").empty());
  CHECK(comparedAnimalWords("with a neck shorter than the giraffe's") ==
        std::vector<std::string>{"giraffe"});
  // Without the compared animal's cues a comparative is its plain word.
  CHECK(glossBodyCues(okapi) == cues(-1, -1, 0, 0));
  const BodyCues giraffe = cues(1, 1, 1, 0);
  CHECK(glossBodyCues(okapi, &giraffe) == cues(0, 0, 0, 0));
  // Cues the gloss makes no comparison for are its own, not the compared animal's.
  CHECK(glossBodyCues("similar to the giraffe but with a long tail", &giraffe) == cues(0, 0, 0, 1));
}

TEST_CASE("gloss body cues: the WordNet senses of the species table", "[species]") {
  // Through the same sense choice as the condition vector (sense 1 of "tiger" is a person), and
  // the compared animal looked up in WordNet.
  CHECK(speciesBodyCues("okapi") == cues(0, 0, 0, 0));    // giraffe's +1 one step down
  CHECK(speciesBodyCues("giraffe") == cues(1, 1, 1, 0));  // "tallest ... very long neck and legs"
  CHECK(speciesBodyCues("American black bear") == cues(0));  // "smaller ... than the brown bear"
  CHECK(speciesBodyCues("jackal") == cues(-1));              // "smaller than a wolf" (wolf: 0)
  CHECK(speciesBodyCues("llama") == cues(-1));               // "related to camels but smaller"
  CHECK(speciesBodyCues("coyote") == cues(-1));              // "small wolf ..."
  CHECK(speciesBodyCues("tiger") == cues(1));                // "large feline of forests ..."
  CHECK(speciesBodyCues("cheetah") == cues(0, 0, 1, 0));     // "long-legged spotted cat"
  CHECK(speciesBodyCues("reindeer") == cues(0));             // "... with large antlers ..."
  CHECK(speciesBodyCues("capybara") == cues(1));  // "pig-sized ... largest living rodent"
  CHECK_THROWS_AS(speciesBodyCues("xyzzyq"), UnknownSpeciesName);
}

TEST_CASE("gloss body cues: which bones each cue is about", "[species]") {
  int size = 0, neck = 0, legs = 0, tail = 0;
  for (int b = 0; b < kNumBones; ++b) {
    size += bodyCueAppliesTo(kCueSize, b);
    neck += bodyCueAppliesTo(kCueNeck, b);
    legs += bodyCueAppliesTo(kCueLegs, b);
    tail += bodyCueAppliesTo(kCueTail, b);
  }
  CHECK(size == kNumBones);
  CHECK(neck == 1);
  CHECK(bodyCueAppliesTo(kCueNeck, kNeck - 1));
  CHECK(legs == 12);  // three bones in each of four limbs
  CHECK(bodyCueAppliesTo(kCueLegs, kLeftFoot - 1));
  CHECK(bodyCueAppliesTo(kCueLegs, kRightWrist - 1));
  CHECK(!bodyCueAppliesTo(kCueLegs, kLeftHip - 1));
  CHECK(tail == 3);
  CHECK(std::string(bodyCueName(kCueLegs)) == "legs");
}
