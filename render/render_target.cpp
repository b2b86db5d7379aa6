#include "render/render_target.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace xmogen::render {

namespace {

void attach(const GlApi& gl, GLuint renderbuffer, int samples, GLenum format, int w, int h,
            GLenum attachment) {
  gl.BindRenderbuffer(GL_RENDERBUFFER, renderbuffer);
  gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, w, h);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, renderbuffer);
}

}  // namespace

RenderTarget::RenderTarget(const GlApi& gl, int width, int height, int samples)
    : gl_(gl), width_(width), height_(height) {
  if (width < 1 || width > 8192 || height < 1 || height > 8192)
    throw std::invalid_argument("render target: size must be 1..8192 each way, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  GLint max_samples = 0;
  gl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
  samples_ = std::clamp(samples, 0, static_cast<int>(max_samples));

  gl.GenFramebuffers(1, &msaa_fbo_);
  gl.GenRenderbuffers(1, &msaa_colour_);
  gl.GenRenderbuffers(1, &msaa_depth_);
  gl.BindFramebuffer(GL_FRAMEBUFFER, msaa_fbo_);
  attach(gl, msaa_colour_, samples_, GL_RGBA8, width, height, GL_COLOR_ATTACHMENT0);
  attach(gl, msaa_depth_, samples_, GL_DEPTH_COMPONENT24, width, height, GL_DEPTH_ATTACHMENT);
  const GLenum msaa_status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);

  gl.GenFramebuffers(1, &resolve_fbo_);
  gl.GenRenderbuffers(1, &resolve_colour_);
  gl.BindFramebuffer(GL_FRAMEBUFFER, resolve_fbo_);
  attach(gl, resolve_colour_, 0, GL_RGBA8, width, height, GL_COLOR_ATTACHMENT0);
  const GLenum resolve_status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  if (msaa_status != GL_FRAMEBUFFER_COMPLETE || resolve_status != GL_FRAMEBUFFER_COMPLETE) {
    release();
    throw std::runtime_error("render target: the driver refuses a " + std::to_string(width) + "x" +
                             std::to_string(height) + " framebuffer with " +
                             std::to_string(samples_) + " samples");
  }
}

RenderTarget::~RenderTarget() { release(); }

void RenderTarget::release() {
  const GLuint fbos[] = {msaa_fbo_, resolve_fbo_};
  const GLuint rbs[] = {msaa_colour_, msaa_depth_, resolve_colour_};
  gl_.DeleteFramebuffers(2, fbos);
  gl_.DeleteRenderbuffers(3, rbs);
  msaa_fbo_ = resolve_fbo_ = msaa_colour_ = msaa_depth_ = resolve_colour_ = 0;
}

void RenderTarget::bind() const {
  gl_.BindFramebuffer(GL_FRAMEBUFFER, msaa_fbo_);
  gl_.Viewport(0, 0, width_, height_);
}

void RenderTarget::resolve() const { resolve(0, 0, width_, height_); }

void RenderTarget::resolve(int x, int y, int w, int h) const {
  gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, msaa_fbo_);
  gl_.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo_);
  gl_.BlitFramebuffer(x, y, x + w, y + h, x, y, x + w, y + h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
}

void RenderTarget::blitResolved(GLuint fbo, int x, int y, int w, int h) const {
  gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo_);
  gl_.BindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
  const bool same = w == width_ && h == height_;
  gl_.BlitFramebuffer(0, 0, width_, height_, x, y, x + w, y + h, GL_COLOR_BUFFER_BIT,
                      same ? GL_NEAREST : GL_LINEAR);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo);
}

RgbImage RenderTarget::read() const {
  resolve();
  gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo_);
  gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
  std::vector<uint8_t> rgba(static_cast<size_t>(width_) * height_ * 4);
  gl_.ReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  gl_.BindFramebuffer(GL_FRAMEBUFFER, msaa_fbo_);
  // GL's rows go bottom up; images here go top down.
  RgbImage image(width_, height_, Rgb{});
  for (int y = 0; y < height_; ++y) {
    const uint8_t* src = &rgba[static_cast<size_t>(height_ - 1 - y) * width_ * 4];
    uint8_t* dst = &image.rgb[static_cast<size_t>(y) * width_ * 3];
    for (int x = 0; x < width_; ++x) std::memcpy(dst + 3 * x, src + 4 * x, 3);
  }
  return image;
}

}  // namespace xmogen::render
