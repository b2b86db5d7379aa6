#include "render/orbit_camera.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace xmogen::render {

namespace {
constexpr float kNear = 0.02f;
constexpr float kFarPerDistance = 50.0f;  // far plane at 50x the distance: the grid fades first
}  // namespace

glm::vec3 OrbitCamera::position() const {
  const float yaw = glm::radians(yaw_deg), pitch = glm::radians(pitch_deg);
  const glm::vec3 back(std::cos(pitch) * std::sin(yaw), std::sin(pitch),
                       std::cos(pitch) * std::cos(yaw));
  return target + distance * back;
}

glm::mat4 OrbitCamera::view() const { return glm::lookAt(position(), target, {0, 1, 0}); }

glm::mat4 OrbitCamera::projection(float aspect) const {
  // The near plane follows the distance so that depth precision holds for a mouse and an
  // elephant alike.
  const float near_plane = std::max(0.001f, std::min(kNear, 0.05f * distance));
  return glm::perspective(glm::radians(fov_y_deg), aspect, near_plane,
                          kFarPerDistance * distance + 10.0f);
}

void OrbitCamera::frame(const glm::vec3& box_min, const glm::vec3& box_max, float aspect,
                        float margin) {
  // Fit the box's eight projected corners, not its bounding sphere: a long, low walk would
  // otherwise leave most of the image empty. Alternate a search for the closest distance at
  // which every corner is inside the image (less the margin) with centring the corners'
  // screen box by moving the target in the view plane; three rounds settle it.
  target = 0.5f * (box_min + box_max);
  const float limit = 1 - 2 * margin;
  const float radius = std::max(0.05f, 0.5f * glm::length(box_max - box_min));
  const auto screenBox = [&](glm::vec2* lo, glm::vec2* hi) {
    const glm::mat4 m = projection(aspect) * view();
    *lo = glm::vec2(1e30f);
    *hi = glm::vec2(-1e30f);
    bool in_front = true;
    for (int c = 0; c < 8; ++c) {
      const glm::vec3 p(c & 1 ? box_max.x : box_min.x, c & 2 ? box_max.y : box_min.y,
                        c & 4 ? box_max.z : box_min.z);
      const glm::vec4 q = m * glm::vec4(p, 1);
      if (q.w <= 0) in_front = false;
      const glm::vec2 ndc = glm::vec2(q) / std::max(q.w, 1e-6f);
      *lo = glm::min(*lo, ndc);
      *hi = glm::max(*hi, ndc);
    }
    return in_front;
  };
  glm::vec2 lo, hi;
  for (int round = 0; round < 3; ++round) {
    float near_d = 0.01f * radius, far_d = 1000 * radius;
    for (int i = 0; i < 40; ++i) {
      distance = std::sqrt(near_d * far_d);  // bisect in log space: the range spans 1e5
      const bool fits = screenBox(&lo, &hi) && std::max({-lo.x, hi.x, -lo.y, hi.y}) <= limit;
      (fits ? far_d : near_d) = distance;
    }
    distance = far_d;
    screenBox(&lo, &hi);
    // Move the target so the corners' screen box is centred: NDC offset times the half-size
    // of the view at the target's distance.
    const float half_h = distance * std::tan(0.5f * glm::radians(fov_y_deg));
    const glm::mat4 v = view();
    const glm::vec3 right(v[0][0], v[1][0], v[2][0]), up(v[0][1], v[1][1], v[2][1]);
    const glm::vec2 centre = 0.5f * (lo + hi);
    target += centre.x * half_h * aspect * right + centre.y * half_h * up;
  }
  // The last centring can push a corner a little out: back off until all fit again.
  while (screenBox(&lo, &hi) && std::max({-lo.x, hi.x, -lo.y, hi.y}) > limit) distance *= 1.01f;
}

void OrbitCamera::orbit(float dx_px, float dy_px) {
  yaw_deg = std::fmod(yaw_deg - 0.4f * dx_px, 360.0f);
  pitch_deg = std::clamp(pitch_deg + 0.4f * dy_px, -89.0f, 89.0f);
}

void OrbitCamera::pan(float dx_px, float dy_px, float height_px) {
  // Metres per pixel at the target's depth, so the point under the cursor stays under it.
  const float metres_per_px =
      2 * distance * std::tan(0.5f * glm::radians(fov_y_deg)) / std::max(1.0f, height_px);
  const glm::mat4 v = view();
  const glm::vec3 right(v[0][0], v[1][0], v[2][0]), up(v[0][1], v[1][1], v[2][1]);
  target += metres_per_px * (-dx_px * right + dy_px * up);
}

void OrbitCamera::zoom(float factor) {
  if (!(factor > 0)) return;
  distance = std::clamp(distance / factor, 0.05f, 1000.0f);
}

glm::vec3 OrbitCamera::project(const glm::vec3& world, int width, int height) const {
  const glm::vec4 clip =
      projection(static_cast<float>(width) / height) * view() * glm::vec4(world, 1);
  const glm::vec3 ndc = glm::vec3(clip) / clip.w;
  return {(ndc.x * 0.5f + 0.5f) * width, (0.5f - ndc.y * 0.5f) * height,
          clip.w > 0 ? ndc.z * 0.5f + 0.5f : -1.0f};
}

}  // namespace xmogen::render
