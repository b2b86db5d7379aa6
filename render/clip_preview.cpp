#include "render/clip_preview.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "core/color_quantize.h"

namespace xmogen::render {

namespace {

const ClipPreviewOptions& checked(const ClipPreviewOptions& o) {
  if (o.width < 16 || o.width > 4096 || o.height < 16 || o.height > 4096)
    throw std::invalid_argument("render: size must be 16..4096 each way, got " +
                                std::to_string(o.width) + "x" + std::to_string(o.height));
  if (o.samples < 0 || o.samples > 16)
    throw std::invalid_argument("render: samples must be 0..16, got " + std::to_string(o.samples));
  return o;
}

}  // namespace

ClipPreview::ClipPreview(const OffscreenContext& context, const MotionClip& clip, BodyPlan plan,
                         double fps, const ClipPreviewOptions& options)
    : options_(checked(options)),
      scene_(clip, plan, fps),
      target_(context.gl(), options.width, options.height, options.samples),
      renderer_(context.gl()) {
  renderer_.check_errors = options.check_errors;
  const float aspect = static_cast<float>(options.width) / options.height;
  const glm::vec3 lo = scene_.boundsMin(), hi = scene_.boundsMax();
  // Each frame's box and centre; the largest half-extents over frames are the figure's box.
  const MotionClip& c = scene_.clip();
  std::vector<glm::vec3> centres;
  glm::vec3 half(0);
  for (int t = 0; t < c.frames; ++t) {
    glm::vec3 f_lo(1e30f), f_hi(-1e30f);
    for (int j = 0; j < kNumJoints; ++j) {
      const Vec3 p = c.joint(t, j);
      const glm::vec3 q(p.x, p.y, p.z);
      f_lo = glm::min(f_lo, q);
      f_hi = glm::max(f_hi, q);
    }
    f_lo.y = std::min(f_lo.y, 0.0f);
    centres.push_back(0.5f * (f_lo + f_hi));
    half = glm::max(half, 0.5f * (f_hi - f_lo));
  }
  const float figure_extent = 2 * std::max(half.x, half.z);
  const float travel = std::max(hi.x - lo.x, hi.z - lo.z);
  if (travel <= 1.5f * std::max(figure_extent, 1e-3f)) {
    camera_.frame(lo, hi, aspect);
  } else {
    // Room for the figure and a stride around it, in every direction on the floor.
    const float room = std::max(half.x, half.z) * 1.3f;
    camera_.frame({-room, 0, -room}, {room, 2 * half.y, room}, aspect);
    const glm::vec3 offset = camera_.target;                // the framed box stands on the origin
    const int window = static_cast<int>(std::lround(fps));  // +-1 s
    for (int t = 0; t < c.frames; ++t) {
      glm::vec3 sum(0);
      int n = 0;
      for (int s = std::max(0, t - window); s <= std::min(c.frames - 1, t + window); ++s, ++n)
        sum += centres[s];
      glm::vec3 centre = sum / static_cast<float>(n);
      centre.y = 0;
      follow_.push_back(centre + offset);
    }
  }
  floor_centre_ = {0.5f * (lo.x + hi.x), 0.5f * (lo.z + hi.z)};
  const float figure_size = scene_.boneRadius() / 0.02f;
  floor_radius_ = std::max({2.0f, 1.5f * glm::length(hi - lo), 3 * figure_size});
}

OrbitCamera ClipPreview::camera(int t) const {
  OrbitCamera camera = camera_;
  if (!follow_.empty()) camera.target = follow_[std::clamp(t, 0, frames() - 1)];
  return camera;
}

RgbImage ClipPreview::renderFrame(int t) {
  target_.bind();
  renderer_.draw(scene_.at(t, options_.style), camera(t), 0, 0, options_.width, options_.height,
                 floor_centre_, floor_radius_);
  return target_.read();
}

GifAnimation renderClipGif(const OffscreenContext& context, const MotionClip& clip, BodyPlan plan,
                           double fps, const ClipPreviewOptions& options) {
  ClipPreview preview(context, clip, plan, fps, options);
  std::vector<RgbImage> frames;
  frames.reserve(static_cast<size_t>(preview.frames()));
  for (int t = 0; t < preview.frames(); ++t) frames.push_back(preview.renderFrame(t));
  GifAnimation gif = quantizeFrames(frames);
  gif.delays_cs = gifFrameDelays(preview.frames(), fps);
  return gif;
}

}  // namespace xmogen::render
