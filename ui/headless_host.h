// The studio without a window: an EGL offscreen context, an ImGui context with its OpenGL3
// renderer and no platform backend, input injected the way ImGui's GLFW backend feeds it
// (io.MousePos, io.MouseDown, io.MouseWheel, io.KeysDown with GLFW key codes, typed
// characters). For the panel tests, `xmogen-studio --headless` and its benchmark.
#pragma once

#include <memory>
#include <string>

#include "core/rgb_image.h"
#include "render/offscreen_context.h"
#include "render/render_target.h"
#include "render/skeleton_renderer.h"
#include "ui/studio_ui.h"

struct ImGuiContext;

namespace xmogen::ui {

class HeadlessStudio {
 public:
  // Throws std::runtime_error when no EGL context comes up (ImGui's OpenGL3 backend loads GL
  // through libGL, which reaches EGL's contexts but not OSMesa's).
  HeadlessStudio(StudioController& controller, int width = 1280, int height = 800);
  ~HeadlessStudio();

  StudioUi& ui() { return *ui_; }
  StudioController& controller() { return ui_->controller(); }
  int width() const { return width_; }
  // GL_RENDERER and GL_VERSION of the offscreen context, for logs.
  std::string glDescription() const { return context_->description(); }
  int height() const { return height_; }

  // One frame of dt seconds: input so far -> panels -> drawn into the offscreen framebuffer.
  // GL errors throw (test mode).
  void frame(double dt = 1.0 / 60);
  void frames(int n, double dt = 1.0 / 60) {
    for (int i = 0; i < n; ++i) frame(dt);
  }
  RgbImage screenshot() const { return target_->read(); }

  // Input for the next frame.
  void mouseMove(float x, float y);
  void mouseButton(int button, bool down);  // 0 left, 1 right, 2 middle
  void wheel(float notches);
  void key(int glfw_key, bool down);  // modifiers too: keys::kLeftControl, kLeftShift
  void type(const std::string& utf8);
  // Press and release a key over two frames, with modifiers held around it.
  void press(int glfw_key, bool ctrl = false, bool shift = false);
  // Left-drag from (x0, y0) to (x1, y1) over a few frames.
  void drag(float x0, float y0, float x1, float y1, int button = 0);
  void click(float x, float y, int button = 0);

 private:
  int width_, height_;
  std::unique_ptr<render::OffscreenContext> context_;
  ImGuiContext* imgui_ = nullptr;
  std::unique_ptr<render::RenderTarget> target_;
  std::unique_ptr<render::SkeletonRenderer> renderer_;
  std::unique_ptr<StudioUi> ui_;
};

}  // namespace xmogen::ui
