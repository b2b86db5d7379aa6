#include "core/clip_edit.h"

#include <stdexcept>
#include <string>

#include "core/zoo_common.h"

namespace xmogen {

namespace {

struct GroundPose {
  Vec3 root;  // pelvis position
  double heading_rad;
};

GroundPose groundPoseOf(const MotionClip& c, int t) {
  const auto f = c.frame(t);
  return {f[kPelvis], facingHeading(f.data())};
}

}  // namespace

MotionClip pasteIntoMask(const MotionClip& original, const MotionClip& generated,
                         const FrameRange& m) {
  if (original.frames != generated.frames)
    throw std::invalid_argument("pasteIntoMask: original has " + std::to_string(original.frames) +
                                " frames, generated " + std::to_string(generated.frames));
  if (m.first < 0 || m.last < m.first || m.last >= original.frames)
    throw std::invalid_argument("pasteIntoMask: mask " + std::to_string(m.first) + ":" +
                                std::to_string(m.last) + " is outside the clip's " +
                                std::to_string(original.frames) + " frames");
  MotionClip out = original;  // everything outside the mask stays bit-identical
  // Anchor: the frame before the mask (or the mask's first frame when it starts the clip).
  const int anchor = m.first > 0 ? m.first - 1 : m.first;
  const GroundPose want = groundPoseOf(original, anchor), have = groundPoseOf(generated, anchor);
  const double yaw = wrapAngle(want.heading_rad - have.heading_rad);
  auto place = [&](const Vec3& p) {
    const Vec3 rel = rotateY(Vec3{p.x - have.root.x, p.y, p.z - have.root.z}, yaw);
    return Vec3{rel.x + want.root.x, rel.y, rel.z + want.root.z};
  };
  // Mismatch at the far edge (the frame after the mask), spread linearly over the mask.
  Vec3 end_shift{};
  double end_yaw = 0;
  const bool has_after = m.last + 1 < original.frames;
  if (has_after) {
    const auto g = generated.frame(m.last + 1);
    std::array<Vec3, kNumJoints> placed;
    for (int j = 0; j < kNumJoints; ++j) placed[j] = place(g[j]);
    const GroundPose o = groundPoseOf(original, m.last + 1);
    end_yaw = wrapAngle(o.heading_rad - facingHeading(placed.data()));
    end_shift = Vec3{o.root.x - placed[kPelvis].x, 0, o.root.z - placed[kPelvis].z};
  }
  for (int t = m.first; t <= m.last; ++t) {
    // 0 at the anchor, 1 at the frame after the mask.
    const double w = has_after ? double(t - anchor) / double(m.last + 1 - anchor) : 0.0;
    const Vec3 pelvis = place(generated.joint(t, kPelvis));
    for (int j = 0; j < kNumJoints; ++j) {
      Vec3 p = place(generated.joint(t, j));
      // Turn about this frame's own pelvis, then slide: the pose itself is never deformed.
      const Vec3 rel = rotateY(Vec3{p.x - pelvis.x, p.y, p.z - pelvis.z}, end_yaw * w);
      p = Vec3{pelvis.x + rel.x, rel.y, pelvis.z + rel.z} + end_shift * w;
      out.setJoint(t, j, p);
    }
  }
  return out;
}

MotionClip alignedTo(const MotionClip& clip, int frame, const MotionClip& target,
                     int target_frame) {
  if (frame < 0 || frame >= clip.frames || target_frame < 0 || target_frame >= target.frames)
    throw std::invalid_argument("alignedTo: frame " + std::to_string(frame) + " of " +
                                std::to_string(clip.frames) + " or target frame " +
                                std::to_string(target_frame) + " of " +
                                std::to_string(target.frames) + " is out of range");
  const GroundPose want = groundPoseOf(target, target_frame), have = groundPoseOf(clip, frame);
  const double yaw = wrapAngle(want.heading_rad - have.heading_rad);
  MotionClip out = clip;
  for (int t = 0; t < clip.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j) {
      const Vec3 p = clip.joint(t, j);
      const Vec3 rel = rotateY(Vec3{p.x - have.root.x, p.y, p.z - have.root.z}, yaw);
      out.setJoint(t, j, Vec3{rel.x + want.root.x, rel.y, rel.z + want.root.z});
    }
  return out;
}

MotionClip clipFrames(const MotionClip& clip, const FrameRange& r) {
  if (r.first < 0 || r.last < r.first || r.last >= clip.frames)
    throw std::invalid_argument("clipFrames: range " + std::to_string(r.first) + ":" +
                                std::to_string(r.last) + " is outside the clip's " +
                                std::to_string(clip.frames) + " frames");
  MotionClip out(r.size());
  const size_t per_frame = static_cast<size_t>(kNumJoints) * 3;
  std::copy(clip.xyz.begin() + r.first * per_frame, clip.xyz.begin() + (r.last + 1) * per_frame,
            out.xyz.begin());
  return out;
}

MotionClip concatClips(const MotionClip& a, const MotionClip& b) {
  MotionClip out(a.frames + b.frames);
  std::copy(a.xyz.begin(), a.xyz.end(), out.xyz.begin());
  std::copy(b.xyz.begin(), b.xyz.end(), out.xyz.begin() + a.xyz.size());
  return out;
}

MotionClip withBoneLengths(const MotionClip& clip, const std::vector<BoneLengths>& lengths) {
  if (static_cast<int>(lengths.size()) != clip.frames)
    throw std::invalid_argument("withBoneLengths: " + std::to_string(lengths.size()) +
                                " bone-length rows for " + std::to_string(clip.frames) + " frames");
  MotionClip out(clip.frames);
  for (int t = 0; t < clip.frames; ++t) {
    const auto f = clip.frame(t);
    std::array<Vec3, kNumJoints> p;
    p[kPelvis] = f[kPelvis];
    for (int j = 1; j < kNumJoints; ++j) {
      Vec3 dir = (f[j] - f[parentOf(j)]).normalized();
      if (dir.norm() == 0) dir = Vec3{0, 0, -1};  // a zero-length bone (tail) grows backwards
      p[j] = p[parentOf(j)] + dir * lengths[t][j - 1];
    }
    out.setFrame(t, p);
  }
  return out;
}

std::vector<BoneLengths> blendBoneLengths(const BoneLengths& a, const BoneLengths& b, int frames) {
  std::vector<BoneLengths> out(std::max(0, frames));
  for (int t = 0; t < frames; ++t) {
    const double w = frames > 1 ? smoothstep(double(t) / (frames - 1)) : 1.0;
    for (int i = 0; i < kNumBones; ++i) out[t][i] = a[i] + (b[i] - a[i]) * w;
  }
  return out;
}

}  // namespace xmogen
