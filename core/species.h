// Species: the rows of resources/species.json (built from ../shared/species/measurements.csv by
// `xmogen species build`). Every length is in metres, every speed in m/s.
//
// Validity rules (checked by SpeciesTable::load):
//  1. id is non-empty, lower-case [a-z0-9_], unique in the table;
//  2. every bone length is finite and >= 0; the tail bones are 0 exactly when has_tail is false;
//     every other bone is > 0 (tail joints of tailless species sit on the pelvis);
//  3. 0 < walk_speed <= trot_speed <= top_speed;
//  4. gaits is non-empty and every entry is a known gait name.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/skeleton.h"

namespace xmogen {

// Locomotion parameters for the procedural zoo (sources in ../shared/species/gait_facts.md).
struct GaitParams {
  double walk_speed_mps = 0;  // typical walking speed
  double trot_speed_mps = 0;  // typical trot (quadrupeds) or jog (bipeds) speed
  double top_speed_mps = 0;   // sprint / fast gallop
  // Gaits the species uses, from this fixed vocabulary:
  // walk, amble, pace, trot, canter, gallop, bound, hop, run, skip.
  std::vector<std::string> gaits;
  bool can_jump = true;  // false for elephants (they cannot leave the ground with all feet)
};

struct Species {
  std::string id;               // "tiger", "human_adult_man"
  std::string display_name;     // "tiger", "adult man"
  std::string scientific_name;  // "Panthera tigris"
  std::string wordnet_lemma;    // WordNet noun used for the condition vector ("tiger")
  std::string family;           // coarse group for captions and splits: felid, canid, human, ...
  BodyPlan plan = BodyPlan::kQuadruped;
  bool has_tail = false;
  BoneLengths bones{};           // reference bone lengths (DESIGN §2), metres
  double shoulder_height_m = 0;  // withers (quadrupeds) / acromion (humans)
  double hip_height_m = 0;       // hip joint height standing: leg length in the Froude sense
  double mass_kg = 0;
  GaitParams gait;
  std::string source;  // where the measurements come from (citation text)

  bool hasGait(std::string_view name) const;
};

}  // namespace xmogen
