#include "render/skeleton_scene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/planted_feet.h"

namespace xmogen::render {

namespace {

glm::vec3 toGlm(const Vec3& v) {
  return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
}

glm::vec4 rgb(int r, int g, int b, float a = 1) { return {r / 255.0f, g / 255.0f, b / 255.0f, a}; }

}  // namespace

glm::vec4 bodyPartColour(BodyPart part) {
  const Rgb c = bodyPartRgb(part);
  return rgb(c.r, c.g, c.b);
}

ClipScene::ClipScene(const MotionClip& clip, BodyPlan plan, double fps)
    : clip_(clip), plan_(plan), foot_joints_(footJoints(plan)) {
  if (clip.frames < 1 || clip.xyz.size() != static_cast<size_t>(clip.frames) * kNumJoints * 3)
    throw std::invalid_argument("render: the clip has no frames or the wrong number of values");
  for (size_t i = 0; i < clip.xyz.size(); ++i)
    if (!std::isfinite(clip.xyz[i]))
      throw std::invalid_argument("render: the clip's position " +
                                  std::to_string(i / 3 / kNumJoints) + "/" +
                                  std::to_string(i / 3 % kNumJoints) + " is not finite");
  planted_ = plantedFeet(clip_, plan_, fps);

  glm::vec3 lo(1e30f), hi(-1e30f);
  for (int t = 0; t < clip.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j) {
      const glm::vec3 p = toGlm(clip.joint(t, j));
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  lo.y = std::min(lo.y, 0.0f);
  hi.y = std::max(hi.y, 0.0f);
  bounds_min_ = lo;
  bounds_max_ = hi;

  // Size of the figure: the diagonal of its first frame's box (not the clip's, which a long walk
  // stretches).
  glm::vec3 f_lo(1e30f), f_hi(-1e30f);
  for (int j = 0; j < kNumJoints; ++j) {
    const glm::vec3 p = toGlm(clip.joint(0, j));
    f_lo = glm::min(f_lo, p);
    f_hi = glm::max(f_hi, p);
  }
  const float size = std::max(0.05f, glm::length(f_hi - f_lo));
  bone_radius_ = 0.02f * size;
  drawn_bone_.assign(kNumJoints, 0);
  for (int j = 1; j < kNumJoints; ++j) {
    float longest = 0;
    for (int t = 0; t < clip.frames; ++t)
      longest =
          std::max(longest, glm::length(toGlm(clip.joint(t, j) - clip.joint(t, parentOf(j)))));
    drawn_bone_[j] = longest > kMinDrawnBoneM;
  }

  const float extent = std::max(hi.x - lo.x, hi.z - lo.z);
  grid_spacing_ = 10;
  for (float s : {0.1f, 0.25f, 0.5f, 1.0f, 2.0f, 5.0f, 10.0f})
    if (extent / s <= 8) {
      grid_spacing_ = s;
      break;
    }
}

bool ClipScene::footPlanted(int frame, int joint) const {
  for (size_t k = 0; k < foot_joints_.size(); ++k)
    if (foot_joints_[k] == joint) return planted_[k].at(static_cast<size_t>(frame));
  return false;
}

void ClipScene::addFigure(int t, float alpha, std::vector<Capsule>* bones,
                          std::vector<Sphere>* joints) const {
  // Ghosts are washed towards white as well as transparent, so they read as "not now" even
  // where they overlap the current pose.
  const auto tint = [&](glm::vec4 c) {
    if (alpha < 1) c = glm::vec4(glm::mix(glm::vec3(c), glm::vec3(1), 0.45f), alpha);
    return c;
  };
  for (int j = 0; j < kNumJoints; ++j) {
    const glm::vec4 colour = tint(bodyPartColour(bodyPartOf(j)));
    const glm::vec3 p = toGlm(clip_.joint(t, j));
    if (j > 0 && !drawn_bone_[j]) continue;  // a zero-length tail: no bone, no joint
    joints->push_back(
        {p, jointRadius(), glm::vec4(glm::mix(glm::vec3(colour), glm::vec3(1), 0.25f), colour.a)});
    if (j > 0) bones->push_back({toGlm(clip_.joint(t, parentOf(j))), p, bone_radius_, colour});
  }
}

SceneFrame ClipScene::at(int t, const SceneStyle& style) const {
  if (style.ghosts_before < 0 || style.ghosts_before > 8 || style.ghosts_after < 0 ||
      style.ghosts_after > 8 || style.ghost_step < 1)
    throw std::invalid_argument("render: ghosts must be 0..8 either side, ghost_step >= 1");
  t = std::clamp(t, 0, clip_.frames - 1);
  SceneFrame scene;
  scene.grid_spacing = style.grid ? grid_spacing_ : 0;  // 0: no grid
  addFigure(t, 1, &scene.bones, &scene.joints);
  // Ghosts before the playhead, then after it, each side farthest first, so that blending in
  // draw order puts the nearer of a side's ghosts on top.
  for (int k = style.ghosts_before; k >= 1; --k) {
    const int g = t - k * style.ghost_step;
    if (g >= 0) addFigure(g, 0.35f / k + 0.1f, &scene.ghost_bones, &scene.ghost_joints);
  }
  for (int k = style.ghosts_after; k >= 1; --k) {
    const int g = t + k * style.ghost_step;
    if (g < clip_.frames) addFigure(g, 0.35f / k + 0.1f, &scene.ghost_bones, &scene.ghost_joints);
  }
  if (style.shadows) {
    // Contact shadows: sharp and dark under a joint near the floor, gone 0.6 figure-sizes up.
    const float size = bone_radius_ / 0.02f;
    for (int j = 0; j < kNumJoints; ++j) {
      if (j > 0 && !drawn_bone_[j]) continue;
      const glm::vec3 p = toGlm(clip_.joint(t, j));
      const float h = std::max(0.0f, p.y) / size;
      const float strength = 0.45f * std::max(0.0f, 1 - h / 0.6f);
      if (strength <= 0) continue;
      scene.shadows.push_back({{p.x, p.z}, jointRadius() * (1.5f + 6 * h), strength});
    }
  }
  if (style.contacts)
    for (size_t k = 0; k < foot_joints_.size(); ++k)
      if (planted_[k][t]) {
        const glm::vec3 f = toGlm(clip_.joint(t, foot_joints_[k]));
        scene.contacts.push_back({{f.x, f.z}, 2.2f * bone_radius_, rgb(40, 160, 90, 0.85f)});
      }
  if (style.trail)
    for (int s = 0; s < clip_.frames; ++s) {
      const glm::vec3 r = toGlm(clip_.joint(s, kPelvis));
      scene.trail.push_back({r.x, 0, r.z});
    }
  return scene;
}

}  // namespace xmogen::render
