// The vocabulary shared by the procedural zoo's motion synthesis and its captions: a clip is a
// species plus 1-3 ActionSpecs played in order with blends between them. The synthesiser must do
// exactly what a spec says (a turn of +90 deg turns left by 90 deg) because the captions are
// written from the spec alone, and tests check captions against the motion.
#pragma once

#include <string_view>
#include <vector>

namespace xmogen {

class Rng;

enum class ActionKind {
  // Locomotion (speed > 0, may curve by turn_deg over the action).
  kWalk,          // both plans
  kTrot,          // quadrupeds: diagonal two-beat; bipeds: jog
  kCanter,        // quadrupeds: three-beat
  kGallop,        // quadrupeds: four-beat with suspension; bipeds: sprint
  kRun,           // bipeds: run with flight phase
  kHop,           // bipeds: hops on one leg; quadrupeds: bound/hop (rabbits, kangaroos)
  kWalkBackward,  // both plans
  kSidestep,      // bipeds: steps sideways towards `side`
  kSkip,          // bipeds
  // In place or short displacement.
  kTurnInPlace,   // both: turn_deg on the spot
  kJump,          // both: `repeats` jumps (forward distance by speed_mps, 0 = on the spot)
  kSit,           // quadrupeds: sit on the haunches; bipeds: sit down on the ground
  kLieDown,       // both
  kStandUp,       // both: only after kSit or kLieDown
  kRearUp,        // quadrupeds: rise onto the hind legs and come down
  kLookAround,    // both
  kGraze,         // quadrupeds: head down to the ground, eats
  kSniff,         // quadrupeds: nose along the ground while creeping forward
  kShake,         // quadrupeds: shakes the body (wet-dog shake); bipeds: shakes the arms out
  kStandStill,    // both: idle breathing and weight shifts
  kPlayBow,       // quadrupeds: front end down, rump up (stretch / invitation to play)
  kPounce,        // quadrupeds: crouch, then leap forward onto the front paws
  kWave,          // bipeds: waves a hand (`side`), `repeats` swings
  kKick,          // bipeds: kicks with a leg (`side`), `repeats` kicks
  kPunch,         // bipeds: punches (`side`, kBoth = alternating), `repeats` punches
  kCrouch,        // bipeds: crouches down and rises
  kDance,         // bipeds: dance steps (side steps, arm swings, hip sway)
  kClap,          // bipeds: claps `repeats` times
  kRaiseArms,     // bipeds: raises both arms overhead and lowers them
  kBow,           // bipeds: bows from the waist
  kSquat,         // bipeds: `repeats` squats
  kJumpingJacks,  // bipeds: `repeats` jumping jacks
  kStretch,       // bipeds: stretches arms up and sideways
  kCount
};

enum class Pace { kSlow, kNormal, kFast };
enum class Side { kNone, kLeft, kRight, kBoth };

struct ActionSpec {
  ActionKind kind = ActionKind::kStandStill;
  Pace pace = Pace::kNormal;
  double duration_s = 0;    // time given to this action inside the clip (blends included)
  double speed_mps = 0;     // ground speed for locomotion and forward jumps; 0 otherwise
  double turn_deg = 0;      // heading change over the action, positive = left (counter-clockwise
                            // seen from above); for locomotion an arc, for kTurnInPlace on the spot
  int repeats = 1;          // jumps, waves, kicks, punches, claps, squats, jacks
  Side side = Side::kNone;  // limb for wave/kick/punch, direction for kSidestep
};

// One candidate of a planner's random choice of the next action.
struct WeightedAction {
  ActionKind kind;
  double weight;  // relative, > 0
};

// Picks one candidate with probability proportional to its weight, using one draw of `rng`
// (the last candidate when rounding leaves the draw past the end). `options` must be non-empty.
ActionKind pickWeighted(const std::vector<WeightedAction>& options, Rng& rng);

// Stable lower-case names ("walk", "turn_in_place", ...) used in meta.jsonl and `data stats`.
std::string_view actionName(ActionKind kind);
bool isLocomotion(ActionKind kind);

}  // namespace xmogen
