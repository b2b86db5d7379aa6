#include "core/zoo.h"

#include "core/zoo_biped.h"
#include "core/zoo_quadruped.h"

namespace xmogen {

std::vector<ActionKind> actionsFor(const Species& species) {
  return species.plan == BodyPlan::kBiped ? bipedActionsFor(species) : quadrupedActionsFor(species);
}

std::vector<ActionSpec> planActions(const Species& species, Rng& rng) {
  return species.plan == BodyPlan::kBiped ? planBipedActions(species, rng)
                                          : planQuadrupedActions(species, rng);
}

MotionClip synthesizeMotion(const Species& species, const std::vector<ActionSpec>& plan, Rng& rng) {
  return species.plan == BodyPlan::kBiped ? synthesizeBiped(species, plan, rng)
                                          : synthesizeQuadruped(species, plan, rng);
}

ZooClip makeZooClip(const Species& species, uint64_t seed, uint64_t index) {
  // Separate streams for planning, motion and captions: changing caption templates must not
  // change the motion of a seed.
  Rng plan_rng = Rng::forStream(seed, index * 3 + 0);
  Rng motion_rng = Rng::forStream(seed, index * 3 + 1);
  Rng caption_rng = Rng::forStream(seed, index * 3 + 2);
  ZooClip clip;
  clip.species_id = species.id;
  clip.actions = planActions(species, plan_rng);
  clip.motion = synthesizeMotion(species, clip.actions, motion_rng);
  clip.captions = captionClip(species, clip.actions, caption_rng);
  return clip;
}

}  // namespace xmogen
