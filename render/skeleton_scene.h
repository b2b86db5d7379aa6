// What the viewport draws for one frame of a clip, as plain geometry (no GL): bones as capsules
// and joints as spheres coloured by body part, ghosts of earlier and later frames, soft contact
// shadows (one blob per joint, softer and fainter the higher it is), the root's trail on the
// floor, discs under planted feet, and the floor grid's spacing. The renderer
// (render/skeleton_renderer.h) turns this into draw calls; tests check the geometry directly.
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "core/body_parts.h"
#include "core/motion_clip.h"

namespace xmogen::render {

struct Capsule {
  glm::vec3 a, b;
  float radius;
  glm::vec4 colour;  // linear-ish sRGB in [0, 1], alpha < 1 for ghosts
};
struct Sphere {
  glm::vec3 centre;
  float radius;
  glm::vec4 colour;
};
struct FloorDisc {  // on y = 0
  glm::vec2 centre_xz;
  float radius;
  glm::vec4 colour;
};
struct ShadowBlob {  // a Gaussian darkening of the floor around (x, z)
  glm::vec2 centre_xz;
  float radius;    // 1/e radius, metres
  float strength;  // darkening at the centre, 0..1
};

// Validity: 0 <= ghosts_before, ghosts_after <= 8; ghost_step >= 1.
struct SceneStyle {
  bool grid = true, shadows = true, trail = true, contacts = true;
  int ghosts_before = 0, ghosts_after = 0;  // onion skins either side of the playhead
  int ghost_step = 5;                       // frames between ghosts
};

struct SceneFrame {
  std::vector<Capsule> bones, ghost_bones;
  std::vector<Sphere> joints, ghost_joints;
  std::vector<ShadowBlob> shadows;
  std::vector<FloorDisc> contacts;
  std::vector<glm::vec3> trail;  // root over the whole clip, on the floor
  float grid_spacing = 1;        // metres between grid lines; 0 = no grid
};

glm::vec4 bodyPartColour(BodyPart part);  // the stick figure's palette, shared

// A clip prepared for drawing: planted feet, figure size and bounds computed once.
class ClipScene {
 public:
  // Throws std::invalid_argument for an empty clip or a non-finite position.
  ClipScene(const MotionClip& clip, BodyPlan plan, double fps = kFps);

  int frames() const { return clip_.frames; }
  const MotionClip& clip() const { return clip_; }
  BodyPlan plan() const { return plan_; }
  // Bone radius in metres: 2% of the figure's size, so a mouse and an elephant look alike.
  float boneRadius() const { return bone_radius_; }
  float jointRadius() const { return 1.45f * bone_radius_; }
  // Box around every joint of every frame and the floor under them (the camera frames it).
  glm::vec3 boundsMin() const { return bounds_min_; }
  glm::vec3 boundsMax() const { return bounds_max_; }
  bool footPlanted(int frame, int joint) const;

  // Frame t, clamped into the clip. Throws std::invalid_argument for an invalid style.
  SceneFrame at(int t, const SceneStyle& style = {}) const;

 private:
  void addFigure(int t, float alpha, std::vector<Capsule>* bones,
                 std::vector<Sphere>* joints) const;

  MotionClip clip_;
  BodyPlan plan_;
  std::vector<int> foot_joints_;
  std::vector<std::vector<uint8_t>> planted_;
  std::vector<uint8_t> drawn_bone_;  // [joint]: bone parent->joint long enough to draw
  float bone_radius_ = 0.02f, grid_spacing_ = 1;
  glm::vec3 bounds_min_{0}, bounds_max_{0};
};

}  // namespace xmogen::render
