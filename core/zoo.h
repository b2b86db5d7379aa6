// The procedural zoo: parametric bipeds and quadrupeds performing phase-driven gaits and actions,
// with captions written from the same action plan (DESIGN §3). Deterministic for a seed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/motion_clip.h"
#include "core/rng.h"
#include "core/species.h"
#include "core/zoo_action.h"

namespace xmogen {

struct ZooClip {
  std::string species_id;
  std::vector<ActionSpec> actions;    // in play order
  MotionClip motion;                  // 20 fps, 2-10 s
  std::vector<std::string> captions;  // 2-3 captions, each describing the whole clip
};

// Actions this species can perform (body plan, gaits, can_jump).
std::vector<ActionKind> actionsFor(const Species& species);

// Plans 1-3 chained actions for one clip (total 2-10 s), varying pace, turns and repeats.
std::vector<ActionSpec> planActions(const Species& species, Rng& rng);

// Synthesises the motion of a plan. Physically sane: planted feet do not slide, nothing goes
// below the floor, bone lengths equal species.bones in every frame. Frame 0 faces +Z at x=z=0.
MotionClip synthesizeMotion(const Species& species, const std::vector<ActionSpec>& plan, Rng& rng);

// 2-3 captions that say what the plan does, naming the species in varied ways.
std::vector<std::string> captionClip(const Species& species, const std::vector<ActionSpec>& plan,
                                     Rng& rng);

// One complete clip from an independent random stream (seed, index).
ZooClip makeZooClip(const Species& species, uint64_t seed, uint64_t index);

}  // namespace xmogen
