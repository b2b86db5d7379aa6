// Shared by the render tests: one offscreen context per process (creating one per test case
// costs ~50 ms with llvmpipe), known poses, and image comparisons.
#pragma once

#include <cmath>
#include <memory>

#include <catch2/catch.hpp>

#include "core/motion_clip.h"
#include "core/rgb_image.h"
#include "core/species_table.h"
#include "render/offscreen_context.h"

namespace xmogen::test {

inline render::OffscreenContext& sharedContext() {
  static std::unique_ptr<render::OffscreenContext> context = render::OffscreenContext::create();
  context->makeCurrent();
  return *context;
}

// A rest pose of a table species held still for `frames` frames, optionally gliding forward
// (+Z) by `metres` over the clip (a trail and ghosts that differ from the pose).
inline MotionClip restClip(const std::string& species_id, int frames, double metres = 0) {
  const Species& s = builtinSpecies().at(species_id);
  const auto pose = restPose(s.plan, s.bones);
  MotionClip clip(frames);
  for (int t = 0; t < frames; ++t) {
    const double dz = frames > 1 ? metres * t / (frames - 1) : 0;
    for (int j = 0; j < kNumJoints; ++j) clip.setJoint(t, j, pose[j] + Vec3{0, 0, dz});
  }
  return clip;
}

inline int channelDistance(Rgb a, Rgb b) {
  return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}

}  // namespace xmogen::test
