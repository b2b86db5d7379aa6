#include "core/foot_cleanup.h"

#include <catch2/catch.hpp>

#include "core/ik.h"
#include "core/motion_metrics.h"
#include "core/motion_quality.h"
#include "core/species_table.h"
#include "core/zoo.h"

using namespace xmogen;

namespace {

MotionClip zooWalk(const Species& s, double speed_share = 1.0) {
  ActionSpec walk;
  walk.kind = ActionKind::kWalk;
  walk.duration_s = 5;
  walk.speed_mps = speed_share * s.gait.walk_speed_mps;
  Rng rng(3);
  return synthesizeMotion(s, {walk}, rng);
}

// A zoo walk with the whole body drifting sideways by `drift_m` per frame: planted feet now skate
// the way a generated clip's feet can, while the walk itself is intact.
MotionClip skatingWalk(const Species& s, double drift_m) {
  MotionClip c = zooWalk(s);
  for (int t = 0; t < c.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j) c.setJoint(t, j, c.joint(t, j) + Vec3{drift_m * t, 0, 0});
  return c;
}

// A zoo walk whose every frame is shifted rigidly by a random offset (horizontal +-`jitter` x the
// pelvis height, vertical half that): the frame-to-frame noise of a decoded generated clip, bones
// intact.
MotionClip jitteringWalk(const Species& s, double jitter) {
  MotionClip c = zooWalk(s);
  const double jitter_m = jitter * restPose(s.plan, s.bones)[kPelvis].y;
  Rng rng(11);
  for (int t = 0; t < c.frames; ++t) {
    const Vec3 d{jitter_m * (2 * rng.uniform() - 1), 0.5 * jitter_m * (2 * rng.uniform() - 1),
                 jitter_m * (2 * rng.uniform() - 1)};
    for (int j = 0; j < kNumJoints; ++j) c.setJoint(t, j, c.joint(t, j) + d);
  }
  return c;
}

// A leg as the tests spoil it: the two-bone chain and the joint that touches the floor (the paw
// below the hock, or the chain's end).
struct Chain {
  int root, mid, end, contact;
};

std::vector<Chain> chainsOf(BodyPlan plan) {
  std::vector<Chain> chains{{kLeftHip, kLeftKnee, kLeftAnkle, kLeftFoot},
                            {kRightHip, kRightKnee, kRightAnkle, kRightFoot}};
  if (plan == BodyPlan::kQuadruped) {
    chains.push_back({kLeftShoulder, kLeftElbow, kLeftWrist, kLeftWrist});
    chains.push_back({kRightShoulder, kRightElbow, kRightWrist, kRightWrist});
  }
  return chains;
}

// Moves the chain's contact joint by `move` at frame t with two-bone IK, so bones keep their
// lengths.
void moveContact(MotionClip& c, int t, const Chain& k, const Vec3& move) {
  const Vec3 root = c.joint(t, k.root), mid = c.joint(t, k.mid), end = c.joint(t, k.end);
  const Vec3 axis = (end - root).normalized();
  const Vec3 pole = (mid - root) - axis * dot(mid - root, axis);
  const TwoBoneResult r =
      solveTwoBone(root, (mid - root).norm(), (end - mid).norm(), end + move, pole);
  const Vec3 shift = r.end - end;
  c.setJoint(t, k.mid, r.mid);
  c.setJoint(t, k.end, r.end);
  if (k.contact != k.end) c.setJoint(t, k.contact, c.joint(t, k.contact) + shift);
}

// A quadruped zoo walk whose paws are pulled down onto the floor in every frame: the swings now
// drag along the ground, as a blurred generated swing does.
MotionClip draggingWalk(const Species& s, double speed_share = 1.0) {
  MotionClip c = zooWalk(s, speed_share);
  for (int t = 0; t < c.frames; ++t)
    for (const Chain& k : chainsOf(BodyPlan::kQuadruped))
      moveContact(c, t, k, Vec3{0, -c.joint(t, k.contact).y, 0});
  return c;
}

MotionClip zooGait(const Species& s, ActionKind kind, double speed_mps) {
  ActionSpec gait;
  gait.kind = kind;
  gait.duration_s = 4;
  gait.speed_mps = speed_mps;
  Rng rng(5);
  return synthesizeMotion(s, {gait}, rng);
}

// A zoo gait whose foot contact joints are each averaged over +-`radius` frames: what a generated
// fast gait looks like. The model blurs over the phase of a stance of 2-4 frames, so the stance
// foot slides on at a good share of the body's speed and the swing is flattened toward the floor.
MotionClip blurredFeet(const Species& s, const MotionClip& clip, int radius) {
  MotionClip c = clip;
  for (const Chain& k : chainsOf(s.plan))
    for (int t = 0; t < clip.frames; ++t) {
      Vec3 mean{};
      int n = 0;
      for (int u = std::max(0, t - radius); u <= std::min(clip.frames - 1, t + radius); ++u, ++n)
        mean = mean + clip.joint(u, k.contact);
      moveContact(c, t, k, mean * (1.0 / n) - clip.joint(t, k.contact));
    }
  return c;
}

// The evaluation's skating of a zoo walk, of `spoiled` (that walk made worse) and of the cleanup
// of `spoiled`.
struct Cleaned {
  MotionClip clip;
  FootCleanupReport report;
  FootSkating zoo, before, after;
};

Cleaned cleanAndMeasure(const Species& s, const MotionClip& walk, const MotionClip& spoiled,
                        const FootCleanupOptions& options = {}) {
  Cleaned c;
  c.clip = cleanFootContacts(spoiled, s.plan, options, &c.report);
  c.zoo = footSkating(walk, s.plan);
  c.before = footSkating(spoiled, s.plan);
  c.after = footSkating(c.clip, s.plan);
  return c;
}

double maxRootShift(const MotionClip& a, const MotionClip& b) {
  double shift = 0;
  for (int t = 0; t < a.frames; ++t)
    shift = std::max(shift, (a.joint(t, kPelvis) - b.joint(t, kPelvis)).norm());
  return shift;
}

}  // namespace

TEST_CASE("foot cleanup lowers skating without moving the root or changing bones", "[cleanup]") {
  for (const char* id : {"human_adult_woman", "dog_labrador", "horse"}) {
    const Species& s = builtinSpecies().at(id);
    const MotionClip skating = skatingWalk(s, 0.006);
    FootCleanupReport rep;
    const MotionClip clean = cleanFootContacts(skating, s.plan, {}, &rep);
    const MotionQuality before = measureMotionQuality(skating, footJoints(s.plan));
    const MotionQuality after = measureMotionQuality(clean, footJoints(s.plan));
    INFO(id << ": contacts " << rep.contacts << ", mean slide " << before.mean_contact_slide_m
            << " -> " << after.mean_contact_slide_m << " m/frame, skating share "
            << before.skating_share << " -> " << after.skating_share);
    CHECK(rep.contacts >= 4);
    CHECK(after.mean_contact_slide_m < 0.5 * before.mean_contact_slide_m);
    // The root moves only by the grounding's one vertical shift.
    const MotionClip grounded = groundClip(skating, s.plan);
    CHECK(maxRootShift(clean, grounded) == 0);
    CHECK(after.max_bone_std_m < 1e-4);
    CHECK(after.max_penetration_m < 0.01);
    // Only legs move.
    for (int t = 0; t < clean.frames; ++t)
      for (int j : {kHead, kLeftCollar, kSpine3, kTail3})
        CHECK((clean.joint(t, j) - grounded.joint(t, j)).norm() == 0);
  }
}

TEST_CASE("foot cleanup plants jittering feet: the evaluation's skating falls", "[cleanup]") {
  // 1.5 cm of frame-to-frame noise for a 1 m pelvis is what the decoded generated clips show
  // (0.3-1.5 m/s of stance-foot speed at 20 fps).
  for (const char* id : {"human_adult_woman", "dog_labrador", "horse", "domestic_cat"}) {
    const Species& s = builtinSpecies().at(id);
    const MotionClip noisy = jitteringWalk(s, 0.015);
    const Cleaned c = cleanAndMeasure(s, zooWalk(s), noisy);
    INFO(id << ": contacts " << c.report.contacts << ", skating " << c.zoo.mean_contact_speed_mps
            << " (zoo) / " << c.before.mean_contact_speed_mps << " (noisy) -> "
            << c.after.mean_contact_speed_mps << " m/s, share " << c.before.skating_share << " -> "
            << c.after.skating_share << ", max foot shift " << c.report.max_foot_shift_m);
    CHECK(c.before.mean_contact_speed_mps > 0.1);
    CHECK(c.after.mean_contact_speed_mps < 0.35 * c.before.mean_contact_speed_mps);
    CHECK(maxRootShift(c.clip, groundClip(noisy, s.plan)) == 0);
    CHECK(measureMotionQuality(c.clip, footJoints(s.plan)).max_bone_std_m < 1e-4);
    // Feet are put on the floor, never under it.
    CHECK(floorPenetration(c.clip) <= floorPenetration(noisy) + 1e-9);
  }
}

TEST_CASE("foot cleanup lifts dragging swings off the floor", "[cleanup]") {
  for (const char* id : {"dog_labrador", "horse", "tiger"}) {
    const Species& s = builtinSpecies().at(id);
    const MotionClip dragging = draggingWalk(s);
    const Cleaned c = cleanAndMeasure(s, zooWalk(s), dragging);
    INFO(id << ": contacts " << c.report.contacts << ", skating " << c.zoo.mean_contact_speed_mps
            << " (zoo) / " << c.before.mean_contact_speed_mps << " (dragging) -> "
            << c.after.mean_contact_speed_mps << " m/s");
    CHECK(c.before.mean_contact_speed_mps > 0.3);
    // Within the 1.5 x of the zoo's own walk that the evaluation asks of generated motion: a
    // quadruped's swing leaves the contact band from its first frame, so no frame pair in the
    // band moves but what a lock could not hold (the 5 s walk starts and ends mid-stride, so
    // the clip's edges are covered too). 1 mm/s: a lock held to within a fraction of a mm.
    CHECK(c.after.mean_contact_speed_mps <= 1.5 * c.zoo.mean_contact_speed_mps + 0.001);
    CHECK(maxRootShift(c.clip, groundClip(dragging, s.plan)) == 0);
    CHECK(measureMotionQuality(c.clip, footJoints(s.plan)).max_bone_std_m < 1e-4);
  }
}

TEST_CASE("foot cleanup: a quadruped's swinging foot leaves the floor from its first frame",
          "[cleanup]") {
  // A generated swing is flattened toward the floor, and a slow walk's short steps get a low arc
  // (a shorter step lifts less): the frames after lift-off and before touch-down, or the whole
  // of a short swing, stay in the contact band while the foot moves. A slow dragging walk, its
  // paws averaged over +-1 frame as the model blurs them.
  for (const char* id : {"dog_labrador", "horse", "tiger", "okapi"}) {
    const Species& s = builtinSpecies().at(id);
    const MotionClip walk = zooWalk(s, 0.4);
    const MotionClip spoiled = blurredFeet(s, draggingWalk(s, 0.4), 1);
    const Cleaned c = cleanAndMeasure(s, walk, spoiled);
    INFO(id << ": contacts " << c.report.contacts << ", skating " << c.zoo.mean_contact_speed_mps
            << " (zoo) / " << c.before.mean_contact_speed_mps << " (spoiled) -> "
            << c.after.mean_contact_speed_mps << " m/s, share " << c.after.skating_share);
    CHECK(c.before.mean_contact_speed_mps > 0.3);
    CHECK(c.after.mean_contact_speed_mps <= 1.5 * c.zoo.mean_contact_speed_mps + 0.001);
    CHECK(measureMotionQuality(c.clip, footJoints(s.plan)).max_bone_std_m < 1e-4);
  }
}

TEST_CASE("foot cleanup holds the short stances of a blurred fast gait", "[cleanup]") {
  // At a gallop the blurred stance foot moves at over half the body's speed: a contact the lock
  // cannot hold whole is cut to what the leg can hold, and the rest swings at the gait's height.
  struct Case {
    const char* id;
    ActionKind kind;
  };
  for (const Case& k :
       {Case{"horse", ActionKind::kGallop}, Case{"dog_labrador", ActionKind::kTrot},
        Case{"tiger", ActionKind::kTrot}, Case{"human_adult_man", ActionKind::kRun}}) {
    const Species& s = builtinSpecies().at(k.id);
    const double speed =
        k.kind == ActionKind::kGallop ? 0.5 * s.gait.top_speed_mps : s.gait.trot_speed_mps;
    const MotionClip fast = zooGait(s, k.kind, speed);
    const MotionClip blurred = blurredFeet(s, fast, 2);
    // Grounding off: this blur lifts every one of a gallop's 2-frame stances off the floor, so
    // the grounding would lower the whole body by what is the blur's error, not the body's (with
    // it, the horse reads 1.10 m/s). Generated gallops are not blurred this far: on the zoo's val
    // captions the grounding lowers their skating (docs/RESULTS.md, "Foot skating" 7).
    FootCleanupOptions trim_only;
    trim_only.ground = false;
    const Cleaned c = cleanAndMeasure(s, fast, blurred, trim_only);
    INFO(k.id << " at " << speed << " m/s: contacts " << c.report.contacts << ", skating "
              << c.zoo.mean_contact_speed_mps << " (zoo) / " << c.before.mean_contact_speed_mps
              << " (blurred) -> " << c.after.mean_contact_speed_mps << " m/s, unreachable "
              << c.report.unreachable_frames);
    CHECK(c.before.mean_contact_speed_mps > 0.15);
    CHECK(c.after.mean_contact_speed_mps < 0.25 * c.before.mean_contact_speed_mps);
    CHECK(maxRootShift(c.clip, blurred) == 0);
    CHECK(measureMotionQuality(c.clip, footJoints(s.plan)).max_bone_std_m < 1e-4);
  }
}

TEST_CASE("foot cleanup leaves clean motion almost unchanged", "[cleanup]") {
  for (const char* id : {"human_adult_man", "dog_labrador"}) {
    const Species& s = builtinSpecies().at(id);
    const MotionClip walk = zooWalk(s);
    const MotionClip out = cleanFootContacts(walk, s.plan);
    // The zoo's planted feet already stand still on the floor: the lock moves them sideways by at
    // most their tiny sway. Its swings may be lifted a little to the cleanup's clearance arc
    // (8% of the pelvis height), never lowered.
    double sideways = 0, lowered = 0, raised = 0;
    for (int t = 0; t < walk.frames; ++t)
      for (int j = 0; j < kNumJoints; ++j) {
        const Vec3 d = out.joint(t, j) - walk.joint(t, j);
        sideways = std::max(sideways, std::hypot(d.x, d.z));
        if (j == kLeftFoot || j == kRightFoot || j == kLeftWrist || j == kRightWrist) {
          lowered = std::max(lowered, -d.y);
          raised = std::max(raised, d.y);
        }
      }
    INFO(id << ": sideways " << sideways << " m, feet lowered " << lowered << ", raised "
            << raised);
    CHECK(sideways < 0.03);
    CHECK(lowered < 0.005);
    CHECK(raised < 0.08 * restPose(s.plan, s.bones)[kPelvis].y);
  }
}

TEST_CASE("grounding moves a sunk or floating clip onto the floor without bending a leg",
          "[cleanup]") {
  for (const char* id : {"human_adult_woman", "horse"}) {
    const Species& s = builtinSpecies().at(id);
    const MotionClip walk = zooWalk(s);
    double zoo_shift = 0;
    groundClip(walk, s.plan, &zoo_shift);
    for (double offset : {-0.04, 0.03}) {
      MotionClip moved = walk;
      for (int t = 0; t < walk.frames; ++t)
        for (int j = 0; j < kNumJoints; ++j)
          moved.setJoint(t, j, walk.joint(t, j) + Vec3{0, offset, 0});
      FootCleanupReport rep;
      const MotionClip out = cleanFootContacts(moved, s.plan, {}, &rep);
      INFO(id << " moved by " << offset << " m: grounding " << rep.ground_shift_m
              << " m (the zoo's own clip " << zoo_shift << ")");
      // Back where the zoo put it, to the zoo's own grounding (float32 joints: 1e-6 m).
      CHECK(std::abs(rep.ground_shift_m + offset - zoo_shift) < 1e-6);
      // The pose above the legs is the moved clip's, only shifted: the legs were not bent to
      // reach the floor.
      for (int t = 0; t < walk.frames; ++t)
        CHECK(std::abs(out.joint(t, kPelvis).y - walk.joint(t, kPelvis).y - zoo_shift) < 1e-6);
      CHECK(floorPenetration(out) < 0.005);
      // Off (edit, transition), the root stays where it was.
      FootCleanupOptions in_place;
      in_place.ground = false;
      CHECK(maxRootShift(cleanFootContacts(moved, s.plan, in_place), moved) == 0);
    }
  }
}

TEST_CASE("foot cleanup of a clip too short to judge returns it unchanged", "[cleanup]") {
  const Species& s = builtinSpecies().at("dog_labrador");
  MotionClip one(1);
  one.setFrame(0, restPose(s.plan, s.bones));
  FootCleanupReport rep;
  const MotionClip out = cleanFootContacts(one, s.plan, {}, &rep);
  CHECK(out.xyz == one.xyz);
  CHECK(rep.contacts == 0);
}
