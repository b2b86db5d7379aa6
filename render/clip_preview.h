// A clip rendered offscreen for files, every frame through SkeletonRenderer into a RenderTarget.
// Camera: when the clip stays near where it starts (its floor extent at most 1.5x the figure's
// size), one fixed camera framing the whole clip, so nothing but the figure moves. A clip that
// travels (a tiger's 8 m walk) would leave the figure a speck that way: the camera then keeps the
// framing of one figure-sized box and follows the figure's centre, smoothed over +-1 s so that
// steps do not shake it; the floor grid shows the travel.
// Behind `xmogen render`, the .gif previews of `xmogen generate`/`export` and the demo.
#pragma once

#include <memory>

#include "core/gif_writer.h"
#include "core/rgb_image.h"
#include "render/offscreen_context.h"
#include "render/orbit_camera.h"
#include "render/render_target.h"
#include "render/skeleton_renderer.h"
#include "render/skeleton_scene.h"

namespace xmogen::render {

// Validity: 16 <= width, height <= 4096; 0 <= samples <= 16.
struct ClipPreviewOptions {
  int width = 480, height = 360;
  int samples = 4;  // MSAA; 0 = aliased
  SceneStyle style;
  bool check_errors = false;  // glGetError after every frame (tests)
};

class ClipPreview {
 public:
  // The context must be current. Throws std::invalid_argument for bad options or clip.
  ClipPreview(const OffscreenContext& context, const MotionClip& clip, BodyPlan plan, double fps,
              const ClipPreviewOptions& options = {});

  int frames() const { return scene_.frames(); }
  const ClipScene& scene() const { return scene_; }
  // The camera of frame t (the same for every frame unless following()).
  OrbitCamera camera(int t = 0) const;
  bool following() const { return !follow_.empty(); }
  const ClipPreviewOptions& options() const { return options_; }
  // Where a world point lands in frame t of the output image (pixels, y down).
  glm::vec3 project(const glm::vec3& world, int t = 0) const {
    return camera(t).project(world, options_.width, options_.height);
  }

  // Frame t (clamped into the clip).
  RgbImage renderFrame(int t);

 private:
  ClipPreviewOptions options_;
  ClipScene scene_;
  OrbitCamera camera_;
  std::vector<glm::vec3> follow_;  // per-frame target when following; empty: fixed camera
  glm::vec2 floor_centre_{0};
  float floor_radius_ = 10;
  RenderTarget target_;
  SkeletonRenderer renderer_;
};

// Every frame, quantised to one palette (core/color_quantize.h), looping at `fps` (at most 50:
// whole-centisecond GIF delays).
GifAnimation renderClipGif(const OffscreenContext& context, const MotionClip& clip, BodyPlan plan,
                           double fps, const ClipPreviewOptions& options = {});

}  // namespace xmogen::render
