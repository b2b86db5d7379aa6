// Biped half of the procedural zoo (humans of every build). See core/zoo.h for the contract and
// core/zoo_biped_internal.h for how a clip is built.
//
// What each ActionKind does for a human (speed_mps, turn_deg, repeats, side as in ActionSpec):
//  kWalk          heel strike / toe off, double support, duty ~0.6-0.68, stride and cadence from
//                 speed and leg length (Alexander 1976), pelvis rotation, bob and sway, arms
//                 swinging against the legs; turn_deg bends the path into an arc (any size,
//                 over 360 deg = walking in circles).
//  kTrot          jog: a run with flight phases at the build's jog speed.
//  kRun           run: flight phases, forefoot landing, elbows bent ~90 deg.
//  kGallop        sprint (a fast run near the build's top speed; bipeds have no gallop).
//  kHop           hops on one leg: `side` is the hopping leg (kNone: whichever is due), the
//                 other leg is held up behind.
//  kSkip          step-hop, step-hop with high knees and big arm swings.
//  kWalkBackward  walks backwards (toe-first landings).
//  kSidestep      steps sideways towards `side` (kLeft = +x, kRight = -x), feet never crossing;
//                 kBoth: to the left, then back to the right.
//  kTurnInPlace   steps on the spot while turning by turn_deg.
//  kJump          `repeats` two-footed jumps: counter-movement crouch, take-off, ballistic flight
//                 (both feet leave the floor), landing and absorb; travels speed_mps * duration
//                 in total (0 = on the spot); turn_deg is spread over the flights.
//  kSit           lowers to the floor, knees up, forearms on the knees (from lying: sits up).
//  kLieDown       lies on the back, knees up (sitting down first when standing).
//  kStandUp       gets up from seated or lying.
//  kLookAround    head and trunk turn to both sides (in any posture).
//  kShake         shakes out the arms.  kStandStill: breathing and slow weight shifts.
//  kWave          `side` hand (kBoth: both) above the head, `repeats` side-to-side swings.
//  kKick          `repeats` front kicks with the `side` leg (kNone: right), guard up.
//  kPunch         `repeats` straight punches with `side` (kBoth alternates, starting left).
//  kCrouch        crouches down, holds, rises.  kBow: bows from the waist.
//  kDance         step-touch side steps with hip sway, bounce and arm pumps.
//  kClap          `repeats` claps.  kRaiseArms: both arms overhead (front or sides) and down.
//  kSquat         `repeats` squats.  kJumpingJacks: `repeats` jacks.
//  kStretch       arms overhead, side bends left and right, arms open wide.
// turn_deg is honoured by locomotion, kTurnInPlace and kJump; other actions keep the heading.
// A standing-only action planned while seated or lying is performed from that posture's blend
// (the planner never does this: after kSit / kLieDown it only picks kLookAround, kWave, kClap,
// kStandStill or kStandUp).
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

// The most any joint of a synthesised biped moves between two frames (metres): 3.2x the build's
// top speed (a swinging foot's ground speed peaks at ~1.8 / (1 - duty factor) times the body's,
// 2.5-3.1x when running) or 14 leg lengths per second for fast limb gestures (kicks, punches),
// whichever is larger, over one 20 fps frame. Tests hold every clip to it.
double bipedMaxJointStep_m(const Species& species);

}  // namespace xmogen
