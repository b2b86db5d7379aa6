// Verb phrases for locomotion and turns on the spot. A phrase is a verb core ("^trot", "^move
// {dir} at a trot") plus a path said from turn_deg (nothing, "forward", "in an arc to the left",
// "in a circle") plus speed words from pace. Cores carry the paces they agree with, so a stroll is
// never fast and a sprint never slow.
#include <cmath>
#include <cstdint>
#include <initializer_list>

#include "core/zoo_caption.h"

namespace xmogen::caption {

namespace {

constexpr uint8_t kSlow = 1, kNormal = 2, kFast = 4, kAny = 7;

enum CoreFlags : uint8_t {
  kNone = 0,
  kNeedsDir = 1,      // the verb needs a path word ("heads forward", never just "heads")
  kOwnParticle = 2,   // the core ends in its own particle ("trots along"): no "forward" after it
  kOwnDirection = 4,  // the core says its direction ("backs up"): no "forward", arcs still fit
  kTailOnly = 8,      // turns only as a trailing clause ("..., and turns left")
  kNoSpeed = 16,      // speed is in the verb ("hurries", "sprints"): no speed words
  kPrefixSpeed = 32,  // speed only as a leading adverb ("quickly moves forward at a trot")
};

struct Core {
  const char* text;
  uint8_t paces;
  uint8_t flags;
};

uint8_t paceBit(Pace pace) {
  switch (pace) {
    case Pace::kSlow:
      return kSlow;
    case Pace::kFast:
      return kFast;
    case Pace::kNormal:
      break;
  }
  return kNormal;
}

bool isFelidOrCanid(const Species& s) { return s.family == "felid" || s.family == "canid"; }

std::vector<Core> coresFor(const ActionSpec& a, const Species& sp) {
  const bool biped = sp.plan == BodyPlan::kBiped;
  const uint8_t pre = kPrefixSpeed;
  const uint8_t bit = paceBit(a.pace);
  std::vector<Core> c;
  // Keeps the cores that agree with the pace.
  const auto add = [&](std::initializer_list<Core> cores) {
    for (const Core& core : cores)
      if (core.paces & bit) c.push_back(core);
  };
  switch (a.kind) {
    case ActionKind::kWalk:
      add({{"^walk", kAny, kNone},
           {"^stroll", kSlow | kNormal, kNone},
           {"^amble", kSlow | kNormal, kNone},
           {"^stride", kNormal | kFast, kNone},
           {"^step", kAny, kNeedsDir},
           {"^move", kAny, kNeedsDir},
           {"^head", kAny, kNeedsDir},
           {"^make {pos} way", kAny, kNeedsDir},
           {"^walk along", kAny, kOwnParticle},
           {"^saunter", kSlow, kNone},
           {"^hurry", kFast, kNoSpeed | kNeedsDir}});
      if (biped) add({{"^march", kNormal | kFast, kNeedsDir}});
      if (!biped && isFelidOrCanid(sp)) add({{"^pad", kSlow | kNormal, kNeedsDir}});
      if (!biped && isHeavy(sp)) add({{"^lumber", kSlow | kNormal, kNeedsDir}});
      break;
    case ActionKind::kTrot:
      if (biped) {
        add({{"^jog", kAny, kNone},
             {"^jog along", kAny, kOwnParticle},
             {"^trot", kSlow | kNormal, kNone},
             {"^move {dir} at a jog", kAny, pre},
             {"^break into a jog", kAny, kOwnParticle | pre},
             {"^do a light jog", kSlow | kNormal, kOwnParticle | kNoSpeed}});
      } else {
        add({{"^trot", kAny, kNone},
             {"^trot along", kAny, kOwnParticle},
             {"^move {dir} at a trot", kAny, pre},
             {"^go {dir} at a trot", kAny, pre},
             {"^break into a trot", kAny, kOwnParticle | pre},
             {"^jog", kSlow | kNormal, kNone}});
      }
      break;
    case ActionKind::kCanter:
      if (!biped) {
        add({{"^canter", kAny, kNone},
             {"^canter along", kAny, kOwnParticle},
             {"^move {dir} at a canter", kAny, pre},
             {"^go {dir} at a canter", kAny, pre},
             {"^break into a canter", kAny, kOwnParticle | pre},
             {"^lope", kSlow | kNormal, kNone},
             {"^lope along", kSlow | kNormal, kOwnParticle}});
        break;
      }
      [[fallthrough]];  // a biped has no three-beat gait: the synthesiser runs
    case ActionKind::kRun:
      add({{"^run", kAny, kNone},
           {"^run along", kAny, kOwnParticle},
           {"^break into a run", kAny, kOwnParticle | pre},
           {"^set off at a run", kAny, kOwnParticle | pre},
           {"^take off running", kNormal | kFast, kOwnParticle | pre},
           {"^rush", kFast, kNoSpeed | kNeedsDir},
           {"^race", kFast, kNoSpeed | kNeedsDir},
           {"^dash", kFast, kNoSpeed | kNeedsDir}});
      break;
    case ActionKind::kGallop:
      if (biped) {
        // A sprint is fast by definition: never add slow words to it.
        add({{"^sprint", kAny, kNoSpeed},
             {"^dash", kAny, kNoSpeed | kNeedsDir},
             {"^race", kAny, kNoSpeed | kNeedsDir},
             {"^break into a sprint", kAny, kNoSpeed | kOwnParticle},
             {"^run as fast as {subj} can", kFast, kNoSpeed | kOwnParticle},
             {"^run {dir} at full speed", kFast, kNoSpeed},
             {"^sprint flat out", kFast, kNoSpeed | kOwnParticle}});
      } else {
        add({{"^gallop", kAny, kNone},
             {"^gallop along", kAny, kOwnParticle},
             {"^run {dir} at a gallop", kAny, pre},
             {"^break into a gallop", kAny, kOwnParticle | pre},
             {"^race {dir} at a gallop", kNormal | kFast, kNoSpeed},
             {"^charge {dir} at a full gallop", kFast, kNoSpeed}});
        if (sp.family != "equid") {
          add({{"^sprint", kNormal | kFast, kNoSpeed}});
          add({{"^run {dir} at full speed", kFast, kNoSpeed}});
        }
      }
      break;
    case ActionKind::kHop:
      if (biped && (a.side == Side::kLeft || a.side == Side::kRight)) {
        // The synthesiser hops on the foot of `side`.
        const bool left = a.side == Side::kLeft;
        add({{left ? "^hop {dir} on {pos} left leg" : "^hop {dir} on {pos} right leg", kAny, pre},
             {left ? "^hop {dir} on the left foot" : "^hop {dir} on the right foot", kAny, pre},
             {left ? "^hop along on {pos} left leg" : "^hop along on {pos} right leg", kAny,
              kOwnParticle | pre},
             {left ? "^bounce along on {pos} left foot" : "^bounce along on {pos} right foot", kAny,
              kOwnParticle | pre},
             {left ? "^do one-legged hops {dir} on the left leg"
                   : "^do one-legged hops {dir} on the right leg",
              kAny, pre}});
      } else if (biped) {
        add({{"^hop {dir} on one leg", kAny, pre},
             {"^hop {dir} on one foot", kAny, pre},
             {"^hop along on one leg", kAny, kOwnParticle | pre},
             {"^bounce along on one foot", kAny, kOwnParticle | pre},
             {"^do a series of one-legged hops", kAny, kOwnParticle | pre},
             {"^hop {dir} on a single leg", kAny, pre}});
      } else {
        add({{"^hop", kAny, kNone},
             {"^bound", kAny, kNone},
             {"^hop along", kAny, kOwnParticle},
             {"^bound along", kAny, kOwnParticle},
             {"^bounce along", kAny, kOwnParticle},
             {"^move {dir} in bounds", kAny, pre}});
      }
      break;
    case ActionKind::kWalkBackward:
      add({{"^walk backwards", kAny, kOwnDirection},
           {"^walk backward", kAny, kOwnDirection},
           {"^step backwards", kAny, kOwnDirection},
           {"^back up", kAny, kOwnDirection},
           {"^back away", kAny, kOwnDirection},
           {"^move backwards", kAny, kOwnDirection},
           {"^walk in reverse", kAny, kOwnDirection}});
      break;
    case ActionKind::kSidestep: {
      const uint8_t f = kOwnDirection | kTailOnly;
      if (a.side == Side::kLeft || a.side == Side::kRight) {
        // `side` is the direction of travel, the subject's own left or right.
        const bool left = a.side == Side::kLeft;
        add({{left ? "^step sideways to the left" : "^step sideways to the right", kAny, f},
             {left ? "^sidestep to the left" : "^sidestep to the right", kAny, f},
             {left ? "^shuffle sideways to the left" : "^shuffle sideways to the right", kAny, f},
             {left ? "^move sideways to {pos} left" : "^move sideways to {pos} right", kAny, f},
             {left ? "^take side steps to the left" : "^take side steps to the right", kAny, f},
             {left ? "^sidestep toward {pos} left" : "^sidestep toward {pos} right", kAny, f}});
      } else if (a.side == Side::kBoth) {
        add({{"^step from side to side", kAny, f},
             {"^shuffle from side to side", kAny, f},
             {"^sidestep back and forth", kAny, f},
             {"^take side steps back and forth", kAny, f},
             {"^move sideways back and forth", kAny, f}});
      } else {
        add({{"^step sideways", kAny, f},
             {"^sidestep", kAny, f},
             {"^shuffle sideways", kAny, f},
             {"^move sideways", kAny, f},
             {"^take side steps", kAny, f}});
      }
      break;
    }
    case ActionKind::kSkip:
      add({{"^skip", kAny, kNone},
           {"^skip along", kAny, kOwnParticle},
           {"^go skipping", kAny, kOwnParticle},
           {"^move {dir} with skipping steps", kAny, pre},
           {"^skip {dir} with bouncy steps", kAny, pre}});
      break;
    default:
      add({{"^move", kAny, kNeedsDir}});
      break;
  }
  return c;
}

// A path: `dir` goes right after the verb (or at {dir}), `tail` ends the phrase.
struct Path {
  std::string dir;
  std::string tail;
};

Path pathFor(double turn_deg, uint8_t flags, Rng& rng) {
  const double a = std::fabs(turn_deg);
  const std::string side(sideWord(turn_deg));
  const bool straight_dir_ok = !(flags & (kOwnParticle | kOwnDirection));
  const bool dir_ok = !(flags & kTailOnly);
  std::vector<Path> options;
  if (a < kMinTurnDeg) {
    // No turn is mentioned under kMinTurnDeg; "straight" only when it nearly is.
    if (straight_dir_ok) {
      options = {{"forward", ""}, {"ahead", ""}, {"forwards", ""}};
      if (a < 15) options.push_back({"straight ahead", ""});
      if (a < 15) options.push_back({"in a straight line", ""});
      if (!(flags & kNeedsDir)) options.push_back({"", ""});
    } else {
      options = {{"", ""}};
    }
    return rng.pick(options);
  }
  const std::string fwd = straight_dir_ok ? "forward" : "";
  if (a < 150) {
    options = {{fwd, " and ^turn " + side},
               {"", " and ^turn to the " + side},
               {fwd, ", curving to the " + side},
               {"", " and ^curve to the " + side},
               {"", " while turning to {pos} " + side},
               {fwd, " and ^make a " + side + " turn"}};
    if (dir_ok) options.push_back({"in an arc to the " + side, ""});
    if (dir_ok) options.push_back({"on a curve to the " + side, ""});
    if (a <= 100) options.push_back({fwd, " and ^veer " + side});
    if (a >= 75 && a <= 105) options.push_back({"", " and ^make a quarter turn to the " + side});
  } else if (a < 210) {
    options = {{fwd, " and ^turn around"},
               {"", " and ^turn around to the " + side},
               {"", " and ^make a u-turn to the " + side},
               {fwd, ", turning around to face the other way"}};
    if (dir_ok) options.push_back({"in a half circle to the " + side, ""});
  } else if (a < 300) {
    options = {{"", " and ^turn " + side},
               {"", " and ^curve around to the " + side},
               {"", " and ^turn most of the way around to the " + side}};
    if (dir_ok) options.push_back({"in a wide curve to the " + side, ""});
  } else {
    // |turn| >= 300 reads as a circle (DESIGN: captions say "walks in a circle").
    const int loops = std::max(1, static_cast<int>(std::lround(a / 360.0)));
    if (loops == 1) {
      options = {{"", " and ^circle to the " + side}, {"", ", circling to the " + side}};
      if (dir_ok) {
        options.push_back({"in a circle", ""});
        options.push_back({"in a full circle", ""});
        options.push_back({"in a circle to the " + side, ""});
        options.push_back({"around in a circle", ""});
        options.push_back({"in a full circle to the " + side, ""});
      }
    } else {
      const std::string times = timesWord(loops, rng);
      options = {{"", " and ^circle to the " + side + " " + times}};
      if (dir_ok) options.push_back({"around in a circle " + times, ""});
      if (dir_ok) options.push_back({"in " + cardinal(loops, rng) + " full circles", ""});
    }
  }
  return rng.pick(options);
}

// Speed words by pace. `gait` is false for walking speeds, true for running gaits.
std::string speedWords(Pace pace, bool gait, bool prefix_only, bool* as_prefix, Rng& rng) {
  std::vector<std::string> prefixable, trailing;
  double p = 0.75;
  if (pace == Pace::kSlow) {
    prefixable = gait ? std::vector<std::string>{"slowly", "gently"}
                      : std::vector<std::string>{"slowly", "unhurriedly"};
    trailing = gait ? std::vector<std::string>{"slowly", "at an easy pace", "at a relaxed pace",
                                               "at a gentle pace"}
                    : std::vector<std::string>{"slowly", "leisurely", "at a slow pace",
                                               "at a leisurely pace", "at an easy pace"};
  } else if (pace == Pace::kFast) {
    prefixable = gait ? std::vector<std::string>{"quickly", "rapidly", "swiftly"}
                      : std::vector<std::string>{"quickly", "briskly", "swiftly", "hurriedly"};
    trailing = gait ? std::vector<std::string>{"quickly", "fast", "at high speed", "at a fast pace",
                                               "rapidly"}
                    : std::vector<std::string>{"quickly", "briskly", "fast", "at a quick pace",
                                               "at a brisk pace"};
  } else {
    p = 0.25;
    prefixable = {"steadily"};
    trailing =
        gait ? std::vector<std::string>{"at a steady pace", "at a moderate speed"}
             : std::vector<std::string>{"at a steady pace", "at a normal pace", "at an even pace"};
  }
  if (!rng.chance(p)) return {};
  *as_prefix = prefix_only || rng.chance(0.35);
  return *as_prefix ? rng.pick(prefixable) : rng.pick(trailing);
}

bool isRunningGait(ActionKind kind) {
  return kind == ActionKind::kTrot || kind == ActionKind::kCanter || kind == ActionKind::kGallop ||
         kind == ActionKind::kRun || kind == ActionKind::kHop;
}

void appendWord(std::string& s, const std::string& word) {
  if (word.empty()) return;
  if (!s.empty() && s.back() != ' ') s += ' ';
  s += word;
}

}  // namespace

std::string locomotionPhrase(const ActionSpec& a, const Species& species, Rng& rng) {
  const std::vector<Core> cores = coresFor(a, species);
  const Core& core = rng.pick(cores);
  Path path = pathFor(a.turn_deg, core.flags, rng);
  // "heads" and "steps" need a path word even when the turn is said in the tail.
  if ((core.flags & kNeedsDir) && path.dir.empty()) path.dir = "forward";

  std::string speed;
  bool prefix = false;
  if (!(core.flags & kNoSpeed))
    speed =
        speedWords(a.pace, isRunningGait(a.kind), (core.flags & kPrefixSpeed) != 0, &prefix, rng);
  std::string text = core.text;
  const size_t slot = text.find("{dir}");
  if (slot != std::string::npos) {
    text.replace(slot, 5, path.dir);
    if (path.dir.empty()) text.erase(slot, 1);  // the space after the slot
  } else if (!speed.empty() && !prefix && path.dir.find(' ') != std::string::npos) {
    // Speed before a long path reads better: "runs quickly in a circle to the left".
    appendWord(text, speed);
    appendWord(text, path.dir);
    speed.clear();
  } else {
    appendWord(text, path.dir);
  }
  if (!speed.empty()) text = prefix ? speed + " " + text : text + " " + speed;
  return text + path.tail;
}

std::string turnInPlacePhrase(const ActionSpec& a, const Species& species, Rng& rng) {
  const double deg = std::fabs(a.turn_deg);
  const std::string side(sideWord(a.turn_deg));
  std::vector<std::string> options;
  if (deg < kMinTurnDeg) {
    // Too small to call a turn: the body only shifts on the spot.
    options = {"^shift {pos} weight on the spot", "^shuffle {pos} feet in place",
               "^adjust {pos} stance", "^shift slightly in place",
               "^reposition {self} on the spot"};
  } else if (deg < 150) {
    options = {"^turn " + side,
               "^turn to the " + side,
               "^turn to {pos} " + side,
               "^pivot to the " + side,
               "^turn " + side + " on the spot",
               "^turn in place to the " + side,
               "^rotate to the " + side + " on the spot"};
    if (deg >= 75 && deg <= 105) options.push_back("^make a quarter turn to the " + side);
  } else if (deg < 210) {
    options = {"^turn around", "^turn around on the spot", "^turn to face the opposite direction",
               "^turn around to the " + side, "^make a half turn to the " + side};
    if (species.plan == BodyPlan::kBiped) options.push_back("^do an about-face");
    if (a.pace == Pace::kFast) options.push_back("^spin around");
  } else if (deg < 300) {
    options = {"^turn " + side + " on the spot", "^turn most of the way around to the " + side,
               "^pivot to the " + side, "^turn in place to the " + side};
    if (deg >= 250 && deg <= 290)
      options.push_back("^turn three quarters of the way around to the " + side);
  } else {
    const int loops = std::max(1, static_cast<int>(std::lround(deg / 360.0)));
    if (loops == 1) {
      options = {"^turn all the way around", "^turn a full circle to the " + side,
                 "^make a complete turn on the spot", "^do a full turn to the " + side,
                 "^rotate a full circle in place"};
      if (a.pace == Pace::kFast) options.push_back("^spin around in a full circle");
    } else {
      const std::string times = timesWord(loops, rng);
      options = {"^turn all the way around " + times, "^turn in a full circle " + times,
                 "^make " + cardinal(loops, rng) + " complete turns to the " + side};
    }
  }
  std::string text = rng.pick(options);
  // Pace tells how fast the body turns.
  if (a.pace != Pace::kNormal && rng.chance(0.5))
    text = (a.pace == Pace::kSlow ? (rng.chance(0.5) ? "slowly " : "gradually ")
                                  : (rng.chance(0.5) ? "quickly " : "swiftly ")) +
           text;
  return text;
}

}  // namespace xmogen::caption
