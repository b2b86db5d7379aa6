// normalizeClip's last check: sources that pass the readers (every value within float32) can
// still leave float32 after scaling and forward kinematics; such a clip is refused, not stored.
#include "core/clip_normalize.h"

#include <cmath>

#include <catch2/catch.hpp>

#include "core/species_table.h"

using namespace xmogen;

namespace {

// The man's rest pose times `factor` over `frames` frames, the root moving forward a little.
JointFrames scaledRest(double factor, int frames) {
  const auto rest = restPose(BodyPlan::kBiped, builtinSpecies().at("human_adult_man").bones);
  JointFrames out(frames);
  for (int t = 0; t < frames; ++t)
    for (int j = 0; j < kNumJoints; ++j)
      out[t].push_back((rest[j] + Vec3{0, 0, 0.05 * t}) * factor);
  return out;
}

}  // namespace

TEST_CASE("normalize: a clip that overflows float32 in metres is refused naming the source",
          "[import]") {
  ClipNormalizeOptions opt;
  opt.metres_per_unit = 10.0;  // 1e38 units of 10 m: beyond float32's 3.4e38
  CHECK_THROWS_WITH(normalizeClip(scaledRest(1e38, 4), opt, "huge.bvh"),
                    Catch::StartsWith("huge.bvh: frame ") && Catch::Contains("not finite"));
  // The same motion at a sane size goes through, every value finite.
  opt.metres_per_unit = 1.0;
  const MotionClip ok = normalizeClip(scaledRest(1.0, 4), opt, "fine.bvh");
  for (float v : ok.xyz) CHECK(std::isfinite(v));
}
