// BVH export: our BVH reader (parseBvh + bvhGlobalPositions) reads the file back to the same
// positions within 1 mm, for both body plans, fps 20/24/30/60, metres and centimetres, several
// rotation orders; the file has 6 root channels, 3 per joint, one order, End Sites on leaves and
// unwrapped Euler curves.
#include "core/bvh_export.h"

#include <cstdio>
#include <filesystem>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/bvh.h"
#include "core/bvh_import.h"
#include "export_test_clips.h"
#include "test_paths.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

// Every frame of a parsed BVH as our 25 joints (by name), in metres.
MotionClip readBackPositions(const BvhFile& bvh, double metres_per_unit) {
  std::array<int, kNumJoints> index;
  for (int j = 0; j < kNumJoints; ++j) {
    index[j] = bvh.find(jointName(j));
    REQUIRE(index[j] >= 0);
  }
  MotionClip clip(bvh.frames);
  for (int t = 0; t < bvh.frames; ++t) {
    const auto g = bvhGlobalPositions(bvh, t);
    for (int j = 0; j < kNumJoints; ++j) clip.setJoint(t, j, g[index[j]] * metres_per_unit);
  }
  return clip;
}

// What the exporter must have written: the solver's rotations slerped to the export fps.
MotionClip exportedMotion(BodyPlan plan, const MotionClip& clip, double fps) {
  const RestSkeleton rest = fitRestSkeleton(plan, {&clip});
  return forwardKinematics(rest, resampleRotations(solveRotations(clip, rest), kFps, fps));
}

struct RoundTrip {
  double max_error_m = 0;         // vs the exported motion, every frame
  double max_source_error_m = 0;  // vs the source clip, frames on the 20 fps grid
  double max_euler_step_deg = 0;  // largest change of any rotation channel between frames
};

RoundTrip roundTrip(BodyPlan plan, const MotionClip& clip, const BvhExportOptions& o) {
  const std::string text = bvhText(plan, clip, kFps, o);
  const BvhFile bvh = parseBvh(text, "exported.bvh");
  REQUIRE(bvh.frame_time_s == Approx(1.0 / o.fps));
  // Structure: root 6 channels (positions first), every joint 3 in the same order, End Sites.
  int end_sites = 0;
  for (const BvhJoint& j : bvh.joints) {
    if (j.end_site) {
      ++end_sites;
      continue;
    }
    REQUIRE(j.channels.size() == (j.parent < 0 ? 6u : 3u));
    const size_t first_rot = j.parent < 0 ? 3 : 0;
    for (size_t c = 0; c < 3; ++c)
      CHECK(static_cast<int>(j.channels[first_rot + c]) ==
            static_cast<int>(BvhChannel::kXrotation) + (o.rotation_order[c] - 'X'));
  }
  CHECK(end_sites == 6);  // head, two toes, two fore feet / wrists, tail tip
  const double metres_per_unit = o.unit == BvhLengthUnit::kCentimetres ? 0.01 : 1.0;
  const MotionClip back = readBackPositions(bvh, metres_per_unit);
  const MotionClip expected = exportedMotion(plan, clip, o.fps);
  REQUIRE(back.frames == expected.frames);
  RoundTrip r;
  r.max_error_m = test::maxJointError(back, expected);
  for (int k = 0; k < back.frames; ++k) {
    const double src = k * kFps / o.fps;
    if (std::abs(src - std::round(src)) > 1e-6) continue;
    for (int j = 0; j < kNumJoints; ++j)
      r.max_source_error_m =
          std::max(r.max_source_error_m,
                   (back.joint(k, j) - clip.joint(static_cast<int>(std::round(src)), j)).norm());
  }
  for (int t = 1; t < bvh.frames; ++t)
    for (int c = 3; c < bvh.channels_per_frame; ++c)
      r.max_euler_step_deg =
          std::max(r.max_euler_step_deg, std::abs(bvh.frame(t)[c] - bvh.frame(t - 1)[c]));
  return r;
}

}  // namespace

TEST_CASE("bvh export round trip through our reader for both body plans", "[bvh][export]") {
  for (const Species* s : test::zooTestSpecies()) {
    const MotionClip walk = test::zooLikeClip(*s, 61), spin = test::zooLikeClip(*s, 41, kFps, true);
    for (double fps : {20.0, 24.0, 30.0, 60.0}) {
      for (const char* order : {"ZYX", "ZXY", "XYZ"}) {
        BvhExportOptions o;
        o.fps = fps;
        o.rotation_order = order;
        o.unit = fps == 30 ? BvhLengthUnit::kCentimetres : BvhLengthUnit::kMetres;
        for (const MotionClip* c : {&walk, &spin}) {
          INFO(s->id << " " << fps << " fps " << order << (c == &spin ? " spin" : " walk"));
          const RoundTrip r = roundTrip(s->plan, *c, o);
          if (std::string(order) == "ZYX")
            std::printf(
                "bvh export: %-16s %s %2.0f fps %s: max error %.4f mm, vs source frames "
                "%.4f mm, largest Euler step %.1f deg\n",
                s->id.c_str(), c == &spin ? "spin" : "walk", fps,
                o.unit == BvhLengthUnit::kCentimetres ? "cm" : "m ", r.max_error_m * 1000,
                r.max_source_error_m * 1000, r.max_euler_step_deg);
          CHECK(r.max_error_m < 1e-3);
          CHECK(r.max_source_error_m < 1e-3);
          // Unwrapped: a 360 deg spin over 40 frames turns 9 deg a frame; never a 360 jump.
          CHECK(r.max_euler_step_deg < 90);
        }
      }
    }
  }
}

TEST_CASE("bvh export of imported real clips reads back", "[bvh][export][realdata]") {
  for (const char* rel : {"realdata/human/cmu_bvh_cgspeed/02_01.bvh",
                          "realdata/animals/dog_mann_bvh/D1_010_KAN01_004.bvh"}) {
    const fs::path f = test::sharedPath(rel);
    if (f.empty()) continue;
    BvhImportReport rep;
    const MotionClip clip = importBvh(f, {}, &rep);
    BvhExportOptions o;
    o.fps = 30;
    const RoundTrip r = roundTrip(rep.plan, clip, o);
    std::printf(
        "bvh export: %s at 30 fps: max error %.4f mm vs the exported motion, %.4f mm vs "
        "source frames, largest Euler step %.1f deg\n",
        rel, r.max_error_m * 1000, r.max_source_error_m * 1000, r.max_euler_step_deg);
    CHECK(r.max_error_m < 1e-3);
    CHECK(r.max_source_error_m < 1e-3);
  }
}

TEST_CASE("bvh export is read by importBvh with our joint-name table", "[bvh][export]") {
  const Species& s = builtinSpecies().at("tiger");
  const MotionClip clip = test::zooLikeClip(s, 40);
  const fs::path file = fs::temp_directory_path() / "xmogen_bvh_export_test.bvh";
  BvhExportOptions o;
  o.fps = 60;
  o.unit = BvhLengthUnit::kCentimetres;
  exportBvh(file, s.plan, clip, kFps, o);
  const RigMapping table = xmogenRigMapping(s.plan);
  BvhImportOptions io;
  io.mapping = &table;
  io.metres_per_unit = 0.01;
  BvhImportReport rep;
  const MotionClip back = importBvh(file, io, &rep);
  CHECK(rep.plan == BodyPlan::kQuadruped);
  CHECK(back.frames == clip.frames);  // 60 fps -> 20 fps
  // Bone lengths survive (the importer renormalises position and facing, not proportions).
  const auto b0 = boneLengthsOf(back.frame(0).data()), s0 = boneLengthsOf(clip.frame(0).data());
  for (int i = 0; i < kNumBones; ++i) CHECK(std::abs(b0[i] - s0[i]) < 1e-3);
  fs::remove(file);
}

TEST_CASE("bvh export refuses bad options", "[bvh][export]") {
  const MotionClip clip = test::zooLikeClip(builtinSpecies().at("tiger"), 5);
  BvhExportOptions o;
  o.rotation_order = "ZZX";
  CHECK_THROWS_AS(bvhText(BodyPlan::kQuadruped, clip, kFps, o), std::invalid_argument);
  o.rotation_order = "ZYX";
  o.fps = 0;
  CHECK_THROWS_AS(bvhText(BodyPlan::kQuadruped, clip, kFps, o), std::invalid_argument);
  CHECK_THROWS_AS(bvhText(BodyPlan::kQuadruped, MotionClip(), kFps), std::invalid_argument);
}
