// An offscreen framebuffer of a given size: multisampled colour + depth (anti-aliasing by MSAA,
// 4 samples where the driver has them) and a single-sample copy to read pixels back from.
#pragma once

#include "core/rgb_image.h"
#include "render/gl_api.h"

namespace xmogen::render {

class RenderTarget {
 public:
  // Throws std::invalid_argument for a size outside 1..8192, std::runtime_error when the driver
  // refuses the framebuffer. The context that owns `gl` must be current.
  RenderTarget(const GlApi& gl, int width, int height, int samples = 4);
  ~RenderTarget();
  RenderTarget(const RenderTarget&) = delete;
  RenderTarget& operator=(const RenderTarget&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  int samples() const { return samples_; }

  // Binds the multisampled framebuffer and sets the viewport to all of it.
  void bind() const;
  // Resolves the samples into the single-sample copy.
  void resolve() const;
  // Resolves only the pixels of (x, y, w, h), GL's bottom-left origin.
  void resolve(int x, int y, int w, int h) const;
  // Copies the resolved image into framebuffer `fbo` with its bottom-left corner at (x, y)
  // (resolve() first); leaves `fbo` bound.
  void blitResolved(GLuint fbo, int x, int y) const { blitResolved(fbo, x, y, width_, height_); }
  // The same, scaled to w x h pixels (bilinear).
  void blitResolved(GLuint fbo, int x, int y, int w, int h) const;
  // Resolves the samples and reads the image back, top row first.
  RgbImage read() const;

 private:
  void release();

  const GlApi& gl_;
  int width_, height_, samples_;
  GLuint msaa_fbo_ = 0, resolve_fbo_ = 0;
  GLuint msaa_colour_ = 0, msaa_depth_ = 0, resolve_colour_ = 0;
};

}  // namespace xmogen::render
