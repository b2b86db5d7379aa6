#include "core/zoo_action.h"

#include "core/rng.h"

namespace xmogen {

std::string_view actionName(ActionKind kind) {
  switch (kind) {
    case ActionKind::kWalk:
      return "walk";
    case ActionKind::kTrot:
      return "trot";
    case ActionKind::kCanter:
      return "canter";
    case ActionKind::kGallop:
      return "gallop";
    case ActionKind::kRun:
      return "run";
    case ActionKind::kHop:
      return "hop";
    case ActionKind::kWalkBackward:
      return "walk_backward";
    case ActionKind::kSidestep:
      return "sidestep";
    case ActionKind::kSkip:
      return "skip";
    case ActionKind::kTurnInPlace:
      return "turn_in_place";
    case ActionKind::kJump:
      return "jump";
    case ActionKind::kSit:
      return "sit";
    case ActionKind::kLieDown:
      return "lie_down";
    case ActionKind::kStandUp:
      return "stand_up";
    case ActionKind::kRearUp:
      return "rear_up";
    case ActionKind::kLookAround:
      return "look_around";
    case ActionKind::kGraze:
      return "graze";
    case ActionKind::kSniff:
      return "sniff";
    case ActionKind::kShake:
      return "shake";
    case ActionKind::kStandStill:
      return "stand_still";
    case ActionKind::kPlayBow:
      return "play_bow";
    case ActionKind::kPounce:
      return "pounce";
    case ActionKind::kWave:
      return "wave";
    case ActionKind::kKick:
      return "kick";
    case ActionKind::kPunch:
      return "punch";
    case ActionKind::kCrouch:
      return "crouch";
    case ActionKind::kDance:
      return "dance";
    case ActionKind::kClap:
      return "clap";
    case ActionKind::kRaiseArms:
      return "raise_arms";
    case ActionKind::kBow:
      return "bow";
    case ActionKind::kSquat:
      return "squat";
    case ActionKind::kJumpingJacks:
      return "jumping_jacks";
    case ActionKind::kStretch:
      return "stretch";
    case ActionKind::kCount:
      break;
  }
  return "unknown";
}

bool isLocomotion(ActionKind kind) {
  switch (kind) {
    case ActionKind::kWalk:
    case ActionKind::kTrot:
    case ActionKind::kCanter:
    case ActionKind::kGallop:
    case ActionKind::kRun:
    case ActionKind::kHop:
    case ActionKind::kWalkBackward:
    case ActionKind::kSidestep:
    case ActionKind::kSkip:
      return true;
    default:
      return false;
  }
}

ActionKind pickWeighted(const std::vector<WeightedAction>& options, Rng& rng) {
  double sum = 0;
  for (const WeightedAction& o : options) sum += o.weight;
  double pick = rng.uniform(0, sum);
  for (const WeightedAction& o : options) {
    if (pick < o.weight) return o.kind;
    pick -= o.weight;
  }
  return options.back().kind;
}

}  // namespace xmogen
