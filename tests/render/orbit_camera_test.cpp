// render/orbit_camera.h: framing keeps a box inside the image, the target lands in the middle,
// and the gestures move the camera the way a DCC tool's do.
#include "render/orbit_camera.h"

#include <catch2/catch.hpp>

namespace xmogen::render {
namespace {

TEST_CASE("framing a box keeps every corner inside the image at any aspect", "[render][camera]") {
  for (float aspect : {0.5f, 1.0f, 4.0f / 3.0f, 2.5f}) {
    OrbitCamera camera;
    const glm::vec3 lo(-0.4f, 0, -0.2f), hi(0.6f, 1.8f, 3.5f);
    camera.frame(lo, hi, aspect);
    const int h = 300, w = static_cast<int>(h * aspect);
    float left = 1e9f, right = 1e9f, top = 1e9f, bottom = 1e9f;
    for (int c = 0; c < 8; ++c) {
      const glm::vec3 corner(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z);
      const glm::vec3 p = camera.project(corner, w, h);
      INFO("aspect " << aspect << " corner " << c << " at " << p.x << ", " << p.y);
      CHECK(p.z > 0);
      CHECK(p.z < 1);
      left = std::min(left, p.x);
      right = std::min(right, w - p.x);
      top = std::min(top, p.y);
      bottom = std::min(bottom, h - p.y);
    }
    INFO("aspect " << aspect << " margins " << left << " " << right << " " << top << " " << bottom);
    // Inside with the 6% margin, centred, and tight: the closer pair of sides at the margin.
    const float mx = 0.06f * w, my = 0.06f * h;
    CHECK(std::min(left, right) >= mx - 1);
    CHECK(std::min(top, bottom) >= my - 1);
    CHECK(left == Approx(right).margin(0.02 * w));
    CHECK(top == Approx(bottom).margin(0.02 * h));
    CHECK((std::min(left, right) < mx + 0.02f * w || std::min(top, bottom) < my + 0.02f * h));
  }
}

TEST_CASE("the default view sees a subject facing +Z from its front-left", "[render][camera]") {
  OrbitCamera camera;
  camera.target = {0, 1, 0};
  const glm::vec3 eye = camera.position();
  CHECK(eye.z > 0);  // in front
  CHECK(eye.x > 0);  // on the subject's left (+X)
  CHECK(eye.y > 1);  // above the target
  // The subject's left (+X) shows on the right of the image, up is up.
  const glm::vec3 left = camera.project({0.3f, 1, 0}, 200, 100);
  const glm::vec3 right = camera.project({-0.3f, 1, 0}, 200, 100);
  CHECK(left.x > right.x);
  CHECK(camera.project({0, 1.5f, 0}, 200, 100).y < camera.project({0, 0.5f, 0}, 200, 100).y);
}

TEST_CASE("pan keeps the point under the cursor, orbit clamps pitch, zoom is bounded",
          "[render][camera]") {
  OrbitCamera camera;
  const int w = 400, h = 300;
  const glm::vec3 target = camera.target;
  const glm::vec3 before = camera.project(target, w, h);
  camera.pan(40, -25, h);
  const glm::vec3 after = camera.project(target, w, h);
  // Dragging right by 40 px moves the scene right by 40 px (the old target follows the cursor).
  CHECK(after.x - before.x == Approx(40).margin(0.5));
  CHECK(after.y - before.y == Approx(-25).margin(0.5));

  camera.orbit(0, 10000);
  CHECK(camera.pitch_deg == Approx(89));
  camera.orbit(0, -100000);
  CHECK(camera.pitch_deg == Approx(-89));
  const float yaw = camera.yaw_deg;
  camera.orbit(25, 0);
  CHECK(camera.yaw_deg == Approx(yaw - 10));

  camera.distance = 4;
  camera.zoom(2);
  CHECK(camera.distance == Approx(2));
  camera.zoom(1e9f);
  CHECK(camera.distance == Approx(0.05f));
  camera.zoom(0);  // ignored, not a division by zero
  CHECK(camera.distance == Approx(0.05f));
  camera.zoom(1e-9f);
  CHECK(camera.distance == Approx(1000));
}

}  // namespace
}  // namespace xmogen::render
