// render/skeleton_renderer.h through render/clip_preview.h: a known pose drawn offscreen puts
// figure pixels where the camera projects its joints and background everywhere away from its
// bones; a full frame matches a golden image; both backends draw the same picture; no frame
// leaves a GL error behind (check_errors throws on one).
#include "render/clip_preview.h"

#include <cstdlib>
#include <filesystem>

#include <catch2/catch.hpp>

#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#include <stb/stb_image.h>

#include "core/png_writer.h"
#include "render_fixtures.h"

namespace xmogen::render {
namespace {

namespace fs = std::filesystem;

Rgb toRgb(const glm::vec3& c) {
  const auto byte = [](float v) { return static_cast<uint8_t>(std::lround(255 * v)); };
  return {byte(c.r), byte(c.g), byte(c.b)};
}

// Distance from p to the segment a-b, in pixels (2-D).
float segmentDistance(glm::vec2 p, glm::vec2 a, glm::vec2 b) {
  const glm::vec2 d = b - a;
  const float len2 = glm::dot(d, d);
  const float u = len2 > 0 ? std::clamp(glm::dot(p - a, d) / len2, 0.0f, 1.0f) : 0.0f;
  return glm::length(p - (a + u * d));
}

ClipPreviewOptions bareOptions(int w, int h) {
  ClipPreviewOptions o;
  o.width = w;
  o.height = h;
  o.check_errors = true;
  o.style.grid = o.style.shadows = o.style.trail = o.style.contacts = false;
  return o;
}

TEST_CASE("a known pose lands where the camera projects it, background elsewhere",
          "[render][skeleton]") {
  OffscreenContext& context = test::sharedContext();
  for (const char* species : {"human_adult_man", "tiger"}) {
    INFO(species);
    const MotionClip clip = test::restClip(species, 1);
    const BodyPlan plan = builtinSpecies().at(species).plan;
    ClipPreview preview(context, clip, plan, kFps, bareOptions(240, 180));
    const RgbImage image = preview.renderFrame(0);
    const ViewColours colours;
    const Rgb background = toRgb(colours.background), floor = toRgb(colours.floor);

    // Every joint's pixel shows the figure: far from both floor and background. The camera is
    // on the subject's left, so a left joint shows its own colour (blue); a right one may be
    // behind the trunk.
    const ClipScene& scene = preview.scene();
    int joints_checked = 0;
    for (int j = 0; j < kNumJoints; ++j) {
      const Vec3 p = clip.joint(0, j);
      if (j > 0 && (p - clip.joint(0, parentOf(j))).norm() < 1e-4) continue;  // no tail
      const glm::vec3 s = preview.project({p.x, p.y, p.z});
      const Rgb c = image.at(static_cast<int>(s.x), static_cast<int>(s.y));
      INFO("joint " << jointName(j) << " at " << s.x << ", " << s.y << ": " << int(c.r) << " "
                    << int(c.g) << " " << int(c.b));
      CHECK(test::channelDistance(c, background) > 40);
      CHECK(test::channelDistance(c, floor) > 40);
      if (bodyPartOf(j) == BodyPart::kLeft) CHECK(c.b > c.r + 30);
      ++joints_checked;
    }
    CHECK(joints_checked >= 22);

    // Pixels well away from every projected bone show only floor or background (or a blend of
    // the two where the floor fades out).
    std::vector<std::pair<glm::vec2, glm::vec2>> segments;
    for (int j = 1; j < kNumJoints; ++j) {
      const Vec3 a = clip.joint(0, parentOf(j)), b = clip.joint(0, j);
      const glm::vec3 pa = preview.project({a.x, a.y, a.z}), pb = preview.project({b.x, b.y, b.z});
      segments.push_back({{pa.x, pa.y}, {pb.x, pb.y}});
    }
    // Joint radius in pixels, generously: the nearest joint is the largest on screen.
    const float radius_px = 2.5f * scene.jointRadius() * 180 /
                            (2 * preview.camera(0).distance * std::tan(glm::radians(17.5f)));
    int far_pixels = 0, far_clean = 0;
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x) {
        float nearest = 1e9f;
        for (const auto& s : segments)
          nearest = std::min(nearest, segmentDistance({x + 0.5f, y + 0.5f}, s.first, s.second));
        if (nearest < radius_px + 3) continue;
        ++far_pixels;
        const Rgb c = image.at(x, y);
        const bool floor_or_background =
            std::min(test::channelDistance(c, background), test::channelDistance(c, floor)) <= 2 ||
            (c.r >= std::min(background.r, floor.r) - 2 &&
             c.r <= std::max(background.r, floor.r) + 2 &&
             c.b >= std::min(background.b, floor.b) - 2 &&
             c.b <= std::max(background.b, floor.b) + 2);
        far_clean += floor_or_background;
      }
    CHECK(far_pixels > image.width * image.height / 2);
    CHECK(far_clean == far_pixels);
  }
}

RgbImage goldenFrame(OffscreenContext& context) {
  // A tiger gliding 1.5 m forward: trail, contact discs (its feet move at 1.5 m/s / 39 frames
  // * 20 fps ~ 0.77 m/s, so none are planted but in a still copy), ghosts, shadows, grid.
  MotionClip clip = test::restClip("tiger", 40, 1.5);
  for (int t = 30; t < 40; ++t) clip.setFrame(t, clip.frame(29));  // stands still at the end
  ClipPreviewOptions o;
  o.width = 200;
  o.height = 150;
  o.check_errors = true;
  o.style.ghosts_before = 2;
  o.style.ghosts_after = 1;
  o.style.ghost_step = 6;
  ClipPreview preview(context, clip, BodyPlan::kQuadruped, kFps, o);
  REQUIRE(preview.scene().at(33, o.style).contacts.size() == 4);
  return preview.renderFrame(33);
}

TEST_CASE("a full frame matches the golden image", "[render][golden]") {
  const fs::path golden = fs::path(XMOGEN_TEST_DATA_DIR) / "render_tiger_golden.png";
  const RgbImage image = goldenFrame(test::sharedContext());
  if (std::getenv("XMOGEN_UPDATE_GOLDEN")) {
    writePng(golden, image);
    WARN("wrote " << golden.string());
  }
  int w = 0, h = 0, n = 0;
  stbi_uc* data = stbi_load(golden.string().c_str(), &w, &h, &n, 3);
  REQUIRE(data != nullptr);
  REQUIRE(w == image.width);
  REQUIRE(h == image.height);
  double total = 0;
  int big = 0;
  for (size_t i = 0; i < image.rgb.size(); ++i) {
    const int d = std::abs(int(image.rgb[i]) - int(data[i]));
    total += d;
    big += d > 24;
  }
  stbi_image_free(data);
  const double mean = total / image.rgb.size();
  INFO("mean |difference| " << mean << " per channel, " << big << " channels off by > 24");
  // llvmpipe versions differ in the last bit of shading and in edge coverage: allow that, not
  // a moved bone (which shifts hundreds of channels by 100+).
  CHECK(mean < 1.5);
  CHECK(big < static_cast<int>(image.rgb.size() / 200));
}

TEST_CASE("EGL and OSMesa draw the same frame", "[render][golden]") {
  auto egl = OffscreenContext::create(GlBackend::kEglDevice);
  const RgbImage a = goldenFrame(*egl);
  egl.reset();
  auto osmesa = OffscreenContext::create(GlBackend::kOsMesa);
  const RgbImage b = goldenFrame(*osmesa);
  osmesa.reset();
  double total = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) total += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
  CHECK(total / a.rgb.size() < 1.0);
}

TEST_CASE("every frame of a clip renders with no GL error and the figure moves",
          "[render][skeleton]") {
  OffscreenContext& context = test::sharedContext();
  ClipPreviewOptions o;
  o.width = 96;
  o.height = 72;
  o.check_errors = true;
  o.style.ghosts_before = o.style.ghosts_after = 2;
  ClipPreview preview(context, test::restClip("human_adult_man", 12, 1.0), BodyPlan::kBiped, kFps,
                      o);
  RgbImage first, last;
  for (int t = 0; t < preview.frames(); ++t) {
    RgbImage image;
    REQUIRE_NOTHROW(image = preview.renderFrame(t));
    if (t == 0) first = image;
    last = image;
  }
  int changed = 0;
  for (size_t i = 0; i < first.rgb.size(); ++i) changed += first.rgb[i] != last.rgb[i];
  CHECK(changed > 100);
}

TEST_CASE("renderClipGif gives one looping frame per clip frame at the clip's rate",
          "[render][skeleton]") {
  OffscreenContext& context = test::sharedContext();
  ClipPreviewOptions o;
  o.width = 64;
  o.height = 48;
  const GifAnimation gif =
      renderClipGif(context, test::restClip("tiger", 6, 0.5), BodyPlan::kQuadruped, 30, o);
  CHECK(gif.frames.size() == 6);
  CHECK(gif.delays_cs == gifFrameDelays(6, 30));
  CHECK(gif.palette.size() <= 256);
  CHECK_NOTHROW(encodeGif(gif));
}

}  // namespace
}  // namespace xmogen::render
