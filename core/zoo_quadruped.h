// Quadruped half of the procedural zoo (every four-legged species). See core/zoo.h for the
// contract.
#pragma once

#include <vector>

#include "core/motion_clip.h"
#include "core/rng.h"
#include "core/species.h"
#include "core/zoo_action.h"

namespace xmogen {

std::vector<ActionKind> quadrupedActionsFor(const Species& species);
std::vector<ActionSpec> planQuadrupedActions(const Species& species, Rng& rng);
MotionClip synthesizeQuadruped(const Species& species, const std::vector<ActionSpec>& plan,
                               Rng& rng);

}  // namespace xmogen
