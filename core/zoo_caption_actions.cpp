// Verb phrases for actions done on the spot or with a short displacement: postures, gestures,
// feeding, play. Counts come from `repeats`, limbs from `side`, tempo words from `pace`, and
// "for a while" from duration_s; nothing else is claimed (no mood, no target, no music).
#include <cmath>

#include "core/zoo_caption.h"

namespace xmogen::caption {

namespace {

using Options = std::vector<std::string>;

// The limb words of a side: "{pos} left hand", "the right hand", "both hands".
struct Limb {
  Options with;      // after "with": "{pos} left hand", "both hands"
  std::string side;  // "left", "right" or "" (for "a left punch")
};

Limb limbFor(Side side, const char* singular, const char* plural) {
  Limb limb;
  const std::string s(singular);
  switch (side) {
    case Side::kLeft:
    case Side::kRight: {
      limb.side = side == Side::kLeft ? "left" : "right";
      limb.with = {"{pos} " + limb.side + " " + s, "the " + limb.side + " " + s};
      break;
    }
    case Side::kBoth:
      limb.with = {"both " + std::string(plural)};
      break;
    case Side::kNone:
      limb.with = {"{pos} " + s};
      break;
  }
  return limb;
}

// "for a while" and the like from the action's duration; nothing for very short actions.
std::string durationWords(double duration_s, Rng& rng) {
  if (duration_s <= 0 || !rng.chance(0.4)) return {};
  if (duration_s < 2.0) return rng.pick(Options{" for a moment", " briefly"});
  if (duration_s < 5.0) return rng.pick(Options{" for a few seconds", " for a moment"});
  return rng.pick(Options{" for a while", " for several seconds"});
}

std::string jumpPhrase(const ActionSpec& a, Rng& rng) {
  const int n = a.repeats;
  const bool forward = a.speed_mps > 0;
  if (n <= 1) {
    Options o = forward ? Options{"^jump forward",   "^leap forward",        "^jump ahead",
                                  "^spring forward", "^take a leap forward", "^do a forward jump"}
                        : Options{"^jump up",           "^jump in place", "^jump on the spot",
                                  "^leap into the air", "^spring up",     "^jump straight up"};
    std::string p = rng.pick(o);
    if (n == 1 && rng.chance(0.25) && p.find(" a ") == std::string::npos) p += " once";
    return p;
  }
  const std::string t = timesWord(n, rng), c = cardinal(n, rng);
  return rng.pick(forward ? Options{"^jump forward " + t, "^leap forward " + t,
                                    "^do " + c + " forward jumps", "^make " + c + " jumps forward",
                                    "^jump ahead " + t}
                          : Options{"^jump up and down " + t, "^jump in place " + t,
                                    "^do " + c + " jumps on the spot", "^leap into the air " + t,
                                    "^spring up " + t});
}

// Jumps may turn the body (turn_deg spread over the jumps): said as a trailing clause, with the
// same thresholds as locomotion.
std::string jumpTurnTail(double turn_deg, Rng& rng) {
  const double a = std::fabs(turn_deg);
  if (a < kMinTurnDeg) return {};
  const std::string side(sideWord(turn_deg));
  if (a < 150)
    return rng.pick(Options{" and ^turn " + side, ", turning to the " + side,
                            " while turning to {pos} " + side});
  if (a < 210)
    return rng.pick(Options{" and ^turn around", ", turning around to the " + side,
                            " and ^land facing the other way"});
  if (a < 300)
    return rng.pick(
        Options{" and ^turn " + side, ", turning most of the way around to the " + side});
  return rng.pick(Options{", turning all the way around", " and ^turn a full circle to the " + side,
                          " while turning all the way around"});
}

std::string standUpPhrase(Posture posture, Rng& rng) {
  if (posture == Posture::kLying)
    return rng.pick(Options{"^get back up", "^get up from the ground", "^rise from the ground",
                            "^stand back up", "^get to {pos} feet"});
  if (posture == Posture::kSitting)
    return rng.pick(Options{"^stand up", "^get up", "^stand back up", "^rise to {pos} feet",
                            "^get back on {pos} feet"});
  return rng.pick(Options{"^stand up", "^get up", "^rise to {pos} feet", "^get to {pos} feet",
                          "^push {self} up to stand"});
}

// Idle actions said in the posture the body is in.
std::string standStillPhrase(Posture posture, Rng& rng) {
  if (posture == Posture::kSitting)
    return rng.pick(Options{"^stay seated", "^sit still", "^remain sitting", "^keep sitting",
                            "^rest in a sitting position"});
  if (posture == Posture::kLying)
    return rng.pick(Options{"^lie still", "^stay lying down", "^rest on the ground",
                            "^remain lying down", "^keep lying on the ground"});
  return rng.pick(Options{"^stand still", "^stand in place", "^stay still", "^stand idle",
                          "^wait in place", "^stand quietly", "^remain standing", "^stand there"});
}

std::string postureClause(Posture posture, Rng& rng) {
  if (posture == Posture::kSitting)
    return rng.pick(Options{" while sitting", " from a sitting position"});
  if (posture == Posture::kLying) return rng.pick(Options{" while lying down", " from the ground"});
  return {};
}

std::string wavePhrase(const ActionSpec& a, bool biped, Rng& rng) {
  const Limb limb = limbFor(a.side, biped ? "hand" : "foreleg", biped ? "hands" : "forelegs");
  const std::string h = rng.pick(limb.with);
  const int n = a.repeats;
  const std::string count = n >= 2 ? " " + timesWord(n, rng) : "";
  Options o = {"^wave " + h + count, "^wave with " + h + count,
               "^raise " + h + " and ^wave" + count, "^lift " + h + " to wave" + count,
               "^wave " + h + " back and forth" + count};
  if (n >= 2)
    o.push_back("^give " + cardinal(n, rng) + " waves with " + h);
  else
    o.push_back("^give a wave with " + h);
  if (biped) o.push_back("^wave hello with " + h + count);
  return rng.pick(o);
}

std::string kickPhrase(const ActionSpec& a, bool biped, Rng& rng) {
  const char* leg = biped ? "leg" : "hind leg";
  const int n = a.repeats;
  std::string with;
  if (a.side == Side::kBoth) {
    with = rng.pick(Options{"alternating legs", "both legs in turn"});
  } else if (a.side == Side::kNone) {
    with = std::string("{pos} ") + leg;
  } else {
    const std::string s = a.side == Side::kLeft ? "left" : "right";
    with =
        rng.pick(Options{"{pos} " + s + " " + leg, "the " + s + " " + leg, "{pos} " + s + " foot"});
  }
  if (n <= 1) {
    Options o = {"^kick with " + with, "^kick out with " + with, "^do a kick with " + with,
                 "^throw a kick with " + with, "^deliver a kick with " + with};
    if (n == 1) o.push_back("^kick once with " + with);  // repeats 0: the count is not known
    return rng.pick(o);
  }
  const std::string t = timesWord(n, rng), c = cardinal(n, rng);
  return rng.pick(Options{"^kick " + t + " with " + with, "^kick out " + t + " with " + with,
                          "^do " + c + " kicks with " + with, "^throw " + c + " kicks with " + with,
                          "^deliver " + c + " kicks with " + with});
}

std::string punchPhrase(const ActionSpec& a, bool biped, Rng& rng) {
  const int n = a.repeats;
  const std::string t = timesWord(std::max(n, 1), rng), c = cardinal(std::max(n, 1), rng);
  if (a.side == Side::kBoth) {
    // kBoth alternates fists, so it takes at least two punches to be true.
    if (n >= 2)
      return rng.pick(Options{
          "^throw " + c + " alternating punches", "^punch " + t + ", alternating fists",
          "^punch " + t + " with both fists in turn", "^throw " + c + " punches, left and right",
          "^box with " + c + " alternating punches"});
    return rng.pick(
        Options{"^throw a punch", "^punch forward", "^jab forward", "^punch out", "^throw a jab"});
  }
  const char* fist = biped ? "fist" : "foreleg";
  std::string with = std::string("{pos} ") + fist;
  std::string side;
  if (a.side == Side::kLeft || a.side == Side::kRight) {
    side = a.side == Side::kLeft ? "left" : "right";
    with = rng.pick(Options{"{pos} " + side + " " + fist, "the " + side + " " + fist,
                            "{pos} " + side + (biped ? " hand" : " foreleg")});
  }
  if (n <= 1) {
    Options o = {"^punch with " + with, "^throw a punch with " + with, "^jab with " + with,
                 "^punch forward with " + with, "^strike with " + with};
    if (!side.empty() && biped) o.push_back("^throw a " + side + " punch");
    return rng.pick(o);
  }
  return rng.pick(Options{"^punch " + t + " with " + with, "^throw " + c + " punches with " + with,
                          "^jab " + t + " with " + with, "^punch forward " + t + " with " + with,
                          "^deliver " + c + " punches with " + with});
}

// Actions whose count is `repeats`; `one` for a single repeat, `many` (with {t} = "three times"
// and {c} = "three") otherwise. repeats <= 0 means the count is unknown: `some` is used.
std::string countedPhrase(int n, const Options& one, const Options& many, const Options& some,
                          Rng& rng) {
  if (n <= 0) return rng.pick(some);
  if (n == 1) return rng.pick(one);
  std::string p = rng.pick(many);
  const std::string t = timesWord(n, rng), c = cardinal(n, rng);
  for (size_t at; (at = p.find("{t}")) != std::string::npos;) p.replace(at, 3, t);
  for (size_t at; (at = p.find("{c}")) != std::string::npos;) p.replace(at, 3, c);
  return p;
}

// Tempo words for actions on the spot ("slowly sits down", "claps quickly").
std::string withTempo(std::string phrase, Pace pace, Rng& rng) {
  if (pace == Pace::kNormal || !rng.chance(0.4)) return phrase;
  const std::string w = pace == Pace::kSlow ? rng.pick(Options{"slowly", "gently"})
                                            : rng.pick(Options{"quickly", "rapidly"});
  return w + " " + phrase;
}

}  // namespace

Posture postureBefore(const std::vector<ActionSpec>& plan, size_t index) {
  Posture p = Posture::kStanding;
  for (size_t i = 0; i < index && i < plan.size(); ++i) {
    if (plan[i].kind == ActionKind::kSit)
      p = Posture::kSitting;
    else if (plan[i].kind == ActionKind::kLieDown)
      p = Posture::kLying;
    else if (plan[i].kind == ActionKind::kStandUp)
      p = Posture::kStanding;
  }
  return p;
}

std::string actionPhrase(const std::vector<ActionSpec>& plan, size_t index, const Species& sp,
                         Rng& rng) {
  const ActionSpec& a = plan[index];
  const Posture posture = postureBefore(plan, index);
  if (isLocomotion(a.kind)) return locomotionPhrase(a, sp, rng);
  const bool biped = sp.plan == BodyPlan::kBiped;
  const std::string feet(frontFeetWord(sp));
  switch (a.kind) {
    case ActionKind::kTurnInPlace:
      return turnInPlacePhrase(a, sp, rng);
    case ActionKind::kJump:
      return withTempo(jumpPhrase(a, rng) + jumpTurnTail(a.turn_deg, rng), a.pace, rng);
    case ActionKind::kSit:
      if (posture == Posture::kLying)
        return withTempo(
            rng.pick(Options{"^sit up", "^sit back up", "^rise to a sitting position",
                             "^push {self} up into a sit", "^get up into a sitting position"}),
            a.pace, rng);
      return withTempo(
          rng.pick(biped ? Options{"^sit down on the ground", "^sit on the floor",
                                   "^sit down on the floor", "^take a seat on the ground",
                                   "^lower {self} to sit on the ground",
                                   "^get down and ^sit on the ground"}
                         : Options{"^sit down", "^sit on {pos} haunches",
                                   "^settle onto {pos} haunches", "^sit back on {pos} haunches",
                                   "^lower {self} into a sitting position", "^drop into a sit"}),
          a.pace, rng);
    case ActionKind::kLieDown:
      return withTempo(
          rng.pick(biped ? Options{"^lie down", "^lie down on the floor", "^lie down on the ground",
                                   "^get down and ^lie on the floor",
                                   "^lower {self} to lie on the ground", "^recline on the ground"}
                         : Options{"^lie down", "^lie down on the ground",
                                   "^settle down onto the ground",
                                   "^lower {self} to lie on the ground",
                                   "^get down and ^lie on the ground", "^bed down"}),
          a.pace, rng);
    case ActionKind::kStandUp:
      return withTempo(standUpPhrase(posture, rng), a.pace, rng);
    case ActionKind::kRearUp:
      return rng.pick(Options{"^rear up", "^rear up on {pos} hind legs",
                              "^rise onto {pos} hind legs and ^come back down",
                              "^lift {pos} front " + feet + " off the ground",
                              "^rear back on {pos} hind legs",
                              "^go up on {pos} hind legs and ^drop back down"});
    case ActionKind::kLookAround:
      return rng.pick(Options{"^look around", "^glance around", "^look about",
                              "^survey {pos} surroundings", "^scan the area", "^peer around",
                              "^look from side to side", "^take a look around"}) +
             postureClause(posture, rng) + durationWords(a.duration_s, rng);
    case ActionKind::kGraze:
      return rng.pick(isHerbivore(sp) && !biped
                          ? Options{"^graze", "^eat grass", "^lower {pos} head to graze",
                                    "^nibble at the grass", "^put {pos} head down to eat grass",
                                    "^munch on grass", "^feed on the grass"}
                          : Options{"^eat from the ground", "^lower {pos} head to eat",
                                    "^feed from the ground", "^put {pos} head down to eat",
                                    "^nibble at something on the ground"}) +
             durationWords(a.duration_s, rng);
    case ActionKind::kSniff: {
      // Creeping forward is only said when the spec gives the creep a speed.
      Options o = {"^sniff the ground",      "^sniff around",
                   "^nose along the ground", "^put {pos} nose to the ground and ^sniff",
                   "^sniff at the ground",   "^follow a scent along the ground"};
      if (a.speed_mps > 0) {
        o.push_back("^creep forward sniffing the ground");
        o.push_back("^sniff along the ground while creeping forward");
      }
      return rng.pick(o) + durationWords(a.duration_s, rng);
    }
    case ActionKind::kShake:
      return withTempo(
          rng.pick(biped ? Options{"^shake {pos} arms out", "^shake out {pos} arms",
                                   "^loosen up by shaking {pos} arms", "^shake {pos} hands out",
                                   "^give {pos} arms a shake", "^shake out {pos} arms and hands"}
                         : Options{"^shake {pos} body", "^shake {self} off", "^give {self} a shake",
                                   "^do a full-body shake", "^shake like a wet dog",
                                   "^shake {pos} whole body"}),
          a.pace, rng);
    case ActionKind::kStandStill:
      return standStillPhrase(posture, rng) + durationWords(a.duration_s, rng);
    case ActionKind::kPlayBow:
      return rng.pick(Options{"^do a play bow", "^drop into a play bow", "^bow playfully",
                              "^lower {pos} front end with {pos} rump in the air",
                              "^stretch {pos} front legs forward with {pos} rump raised",
                              "^crouch down in front and ^raise {pos} hindquarters"});
    case ActionKind::kPounce:
      return rng.pick(Options{"^pounce", "^pounce forward", "^crouch and ^pounce",
                              "^leap forward onto {pos} front " + feet,
                              "^spring forward in a pounce", "^crouch low and ^pounce forward",
                              "^make a pounce"});
    case ActionKind::kWave:
      return withTempo(wavePhrase(a, biped, rng), a.pace, rng);
    case ActionKind::kKick:
      return withTempo(kickPhrase(a, biped, rng), a.pace, rng);
    case ActionKind::kPunch:
      return withTempo(punchPhrase(a, biped, rng), a.pace, rng);
    case ActionKind::kCrouch:
      return withTempo(
          rng.pick(Options{
              "^crouch down and ^rise again", "^crouch and ^stand back up",
              "^duck down and ^come back up", "^bend {pos} knees into a crouch and ^rise",
              "^drop into a crouch and ^get back up", "^crouch low and ^straighten up again"}),
          a.pace, rng);
    case ActionKind::kDance:
      return rng.pick(Options{"^dance", "^dance around", "^do a little dance",
                              "^sway {pos} hips and ^step from side to side",
                              "^dance with swinging arms", "^perform some dance steps",
                              "^bust a move"}) +
             durationWords(a.duration_s, rng);
    case ActionKind::kClap:
      return withTempo(
          countedPhrase(
              a.repeats,
              {"^clap once", "^clap {pos} hands once", "^give a single clap",
               "^clap {pos} hands together once", "^bring {pos} hands together in a clap"},
              {"^clap {t}", "^clap {pos} hands {t}", "^give {c} claps",
               "^bring {pos} hands together {t}", "^clap {pos} hands together {t}"},
              {"^clap", "^clap {pos} hands", "^applaud", "^clap {pos} hands together",
               "^give a few claps"},
              rng),
          a.pace, rng);
    case ActionKind::kRaiseArms:
      return withTempo(
          rng.pick(Options{"^raise both arms overhead and ^lower them",
                           "^lift {pos} arms above {pos} head", "^put {pos} arms up in the air",
                           "^raise {pos} hands above {pos} head and ^bring them down",
                           "^reach both arms up high and ^lower them again",
                           "^raise {pos} arms up and ^put them back down"}),
          a.pace, rng);
    case ActionKind::kBow:
      return withTempo(
          rng.pick(Options{"^bow", "^bow from the waist", "^take a bow",
                           "^bend forward at the waist in a bow", "^give a bow", "^bow forward"}),
          a.pace, rng);
    case ActionKind::kSquat:
      return withTempo(
          countedPhrase(
              a.repeats,
              {"^squat once", "^do a squat", "^squat down and ^stand back up",
               "^perform a single squat", "^drop into a squat and ^rise"},
              {"^squat {t}", "^do {c} squats", "^squat down and up {t}", "^perform {c} squats",
               "^do a set of {c} squats"},
              {"^squat", "^do squats", "^squat down and up", "^perform squats", "^do some squats"},
              rng),
          a.pace, rng);
    case ActionKind::kJumpingJacks:
      return withTempo(
          countedPhrase(a.repeats,
                        {"^do a jumping jack", "^perform a single jumping jack",
                         "^do one star jump", "^do one jumping jack", "^complete a jumping jack"},
                        {"^do {c} jumping jacks", "^perform {c} jumping jacks",
                         "^do a set of {c} jumping jacks", "^do {c} star jumps",
                         "^complete {c} jumping jacks"},
                        {"^do jumping jacks", "^perform jumping jacks", "^do some star jumps",
                         "^do a set of jumping jacks", "^complete some jumping jacks"},
                        rng),
          a.pace, rng);
    case ActionKind::kStretch:
      return withTempo(
          rng.pick(Options{"^stretch", "^stretch {pos} arms up and out", "^do a stretch",
                           "^stretch {pos} arms overhead and out to the sides",
                           "^reach up and ^stretch", "^stretch out {pos} arms"}),
          a.pace, rng);
    default:
      break;
  }
  return rng.pick(Options{"^move", "^move around", "^shift around"});
}

}  // namespace xmogen::caption
