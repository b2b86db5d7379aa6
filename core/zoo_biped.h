// Biped half of the procedural zoo (humans of every build). See core/zoo.h for the contract.
#pragma once

#include <vector>

#include "core/motion_clip.h"
#include "core/rng.h"
#include "core/species.h"
#include "core/zoo_action.h"

namespace xmogen {

std::vector<ActionKind> bipedActionsFor(const Species& species);
std::vector<ActionSpec> planBipedActions(const Species& species, Rng& rng);
MotionClip synthesizeBiped(const Species& species, const std::vector<ActionSpec>& plan, Rng& rng);

}  // namespace xmogen
