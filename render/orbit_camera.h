// The viewport's camera: a perspective camera orbiting a target point, the way DCC tools move
// (orbit = turn about the target, pan = move the target in the view plane, zoom = change the
// distance). No GL here: the matrices are plain glm, so framing and projection are tested
// without a context.
//
// Angles: yaw is the camera's azimuth about +Y measured from +Z towards +X (the subject's
// left), pitch its elevation above the floor. The default, yaw 35 deg and pitch 20 deg, sees a
// subject facing +Z in 3/4 view from its front-left, as the software preview does.
#pragma once

#include <glm/glm.hpp>

namespace xmogen::render {

class OrbitCamera {
 public:
  float yaw_deg = 35, pitch_deg = 20;
  float distance = 4;  // metres from the target
  glm::vec3 target{0, 1, 0};
  float fov_y_deg = 35;  // vertical field of view

  glm::vec3 position() const;
  glm::mat4 view() const;
  glm::mat4 projection(float aspect) const;  // aspect = width / height

  // Frames the box: as close as the angles allow with all eight corners inside the image, less
  // `margin` (a fraction of the image) on every side, their screen box centred. Keeps the
  // angles.
  void frame(const glm::vec3& box_min, const glm::vec3& box_max, float aspect,
             float margin = 0.06f);

  // Mouse gestures, in pixels of a viewport `height_px` tall.
  void orbit(float dx_px, float dy_px);  // 0.4 deg per pixel; pitch kept within -89..89 deg
  void pan(float dx_px, float dy_px, float height_px);  // the target follows the cursor
  void zoom(float factor);  // distance / factor, kept within 0.05..1000 m

  // A world point in pixels of a width x height image: x right, y down, pixel (i, j) covering
  // [i, i+1) x [j, j+1). z is the window depth in [0, 1] (0 = near plane); points behind the
  // camera give z outside [0, 1].
  glm::vec3 project(const glm::vec3& world, int width, int height) const;
};

}  // namespace xmogen::render
