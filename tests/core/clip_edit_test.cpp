#include "core/clip_edit.h"

#include <cstring>

#include <catch2/catch.hpp>

#include "core/species_table.h"
#include "core/zoo.h"

using namespace xmogen;

namespace {

MotionClip walkClip(const char* species, double turn_deg, uint64_t seed) {
  const Species& s = builtinSpecies().at(species);
  ActionSpec walk;
  walk.kind = ActionKind::kWalk;
  walk.duration_s = 6;
  walk.speed_mps = s.gait.walk_speed_mps;
  walk.turn_deg = turn_deg;
  Rng rng(seed);
  return synthesizeMotion(s, {walk}, rng);
}

// The same motion placed elsewhere: a "generation" whose root drifted away from the original.
MotionClip movedElsewhere(const MotionClip& c, double yaw, const Vec3& shift) {
  MotionClip out = c;
  for (int t = 0; t < c.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j) out.setJoint(t, j, rotateY(c.joint(t, j), yaw) + shift);
  return out;
}

double rootStep(const MotionClip& c, int t) {
  const Vec3 a = c.joint(t, kPelvis), b = c.joint(t + 1, kPelvis);
  return std::hypot(b.x - a.x, b.z - a.z);
}

}  // namespace

TEST_CASE("pasteIntoMask: outside the mask bit-identical, root continuous at both edges",
          "[edit]") {
  const MotionClip original = walkClip("human_adult_man", 0, 1);
  // The generated clip is a different walk (curving left), placed far away.
  const MotionClip generated = movedElsewhere(walkClip("human_adult_man", 60, 2), 1.2, {5, 0, -3});
  const FrameRange mask{40, 80};
  const MotionClip out = pasteIntoMask(original, generated, mask);
  for (int t = 0; t < out.frames; ++t) {
    if (t >= mask.first && t <= mask.last) continue;
    CHECK(std::memcmp(&out.xyz[size_t(t) * kNumJoints * 3],
                      &original.xyz[size_t(t) * kNumJoints * 3],
                      kNumJoints * 3 * sizeof(float)) == 0);
  }
  // No jump at the edges: the root step into and out of the mask is like a walking step.
  const double step = rootStep(original, 20);
  CHECK(rootStep(out, mask.first - 1) < 2.5 * step + 0.01);
  CHECK(rootStep(out, mask.last) < 2.5 * step + 0.01);
  // Facing is continuous at the edges too (within a walking step's turn).
  const auto a = out.frame(mask.first - 1), b = out.frame(mask.first);
  CHECK(std::abs(radToDeg(wrapAngle(facingHeading(b.data()) - facingHeading(a.data())))) < 8);
  const auto c = out.frame(mask.last), d = out.frame(mask.last + 1);
  CHECK(std::abs(radToDeg(wrapAngle(facingHeading(d.data()) - facingHeading(c.data())))) < 8);
  // Poses inside are the generated ones, moved rigidly: bone lengths are the generated clip's.
  const auto g = generated.frame(60), o = out.frame(60);
  const BoneLengths lg = boneLengthsOf(g.data()), lo = boneLengthsOf(o.data());
  for (int i = 0; i < kNumBones; ++i) CHECK(lo[i] == Approx(lg[i]).margin(1e-5));
}

TEST_CASE("pasteIntoMask: regenerating the same motion changes nothing", "[edit]") {
  const MotionClip original = walkClip("dog_labrador", 30, 4);
  const MotionClip out = pasteIntoMask(original, original, {10, 50});
  for (size_t i = 0; i < out.xyz.size(); ++i)
    CHECK(out.xyz[i] == Approx(original.xyz[i]).margin(1e-5));
  CHECK_THROWS_WITH(pasteIntoMask(original, original, {50, 10}), Catch::Contains("outside"));
  CHECK_THROWS_AS(pasteIntoMask(original, MotionClip(3), {0, 1}), std::invalid_argument);
}

TEST_CASE("withBoneLengths grows bones smoothly from one species to another", "[edit]") {
  const MotionClip clip = walkClip("dog_labrador", 0, 5);
  const BoneLengths a = builtinSpecies().at("dog_labrador").bones;
  const BoneLengths b = builtinSpecies().at("gray_wolf").bones;
  const auto lengths = blendBoneLengths(a, b, clip.frames);
  const MotionClip out = withBoneLengths(clip, lengths);
  for (int t : {0, clip.frames / 2, clip.frames - 1}) {
    const auto f = out.frame(t);
    const BoneLengths got = boneLengthsOf(f.data());
    for (int i = 0; i < kNumBones; ++i) CHECK(got[i] == Approx(lengths[t][i]).margin(1e-5));
    // Directions are the clip's own.
    const auto src = clip.frame(t);
    const Vec3 d0 = (src[kLeftKnee] - src[kLeftHip]).normalized();
    const Vec3 d1 = (f[kLeftKnee] - f[kLeftHip]).normalized();
    CHECK(dot(d0, d1) == Approx(1).margin(1e-5));
  }
  for (int i = 0; i < kNumBones; ++i) {
    CHECK(lengths.front()[i] == a[i]);
    CHECK(lengths.back()[i] == Approx(b[i]));
  }
  CHECK_THROWS_AS(withBoneLengths(clip, {}), std::invalid_argument);
}

TEST_CASE("alignedTo: a moved copy lands back on the original, frames and concat keep bytes",
          "[edit]") {
  const MotionClip walk = walkClip("horse", 40, 5);
  const MotionClip moved = movedElsewhere(walk, 1.1, Vec3{3.0, 0.0, -2.0});
  const MotionClip back = alignedTo(moved, 17, walk, 17);
  double max_error = 0;
  for (size_t i = 0; i < walk.xyz.size(); ++i)
    max_error = std::max(max_error, double(std::abs(back.xyz[i] - walk.xyz[i])));
  CHECK(max_error < 1e-4);
  // Heights never change under a ground move.
  for (int t = 0; t < walk.frames; t += 7)
    CHECK(back.joint(t, kPelvis).y == Approx(walk.joint(t, kPelvis).y).margin(1e-6));

  const MotionClip head = clipFrames(walk, {0, 9}), tail = clipFrames(walk, {10, walk.frames - 1});
  const MotionClip whole = concatClips(head, tail);
  REQUIRE(whole.frames == walk.frames);
  CHECK(std::memcmp(whole.xyz.data(), walk.xyz.data(), walk.xyz.size() * sizeof(float)) == 0);
  CHECK_THROWS_AS(clipFrames(walk, {5, walk.frames}), std::invalid_argument);
  CHECK_THROWS_AS(alignedTo(walk, walk.frames, walk, 0), std::invalid_argument);
}
