// The studio's window: GLFW (OpenGL 3.3 core, 4x MSAA), Dear ImGui's GLFW and OpenGL3 backends,
// the viewport drawn by render::SkeletonRenderer through the window's own GL functions.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "app/studio/studio_host.h"
#include "render/gl_api.h"
#include "render/skeleton_renderer.h"
#include "ui/studio_ui.h"

struct GLFWwindow;
struct ImGuiContext;

namespace xmogen::studio {

class GlfwHost final : public StudioHost {
 public:
  // Opens the window (width x height screen units). Throws std::runtime_error, "no display
  // (set DISPLAY or use --headless)" when GLFW cannot start.
  GlfwHost(ui::StudioController& controller, int width, int height);
  ~GlfwHost() override;
  GlfwHost(const GlfwHost&) = delete;
  GlfwHost& operator=(const GlfwHost&) = delete;

  ui::StudioUi& ui() override { return *ui_; }
  // Events -> panels -> drawn -> swapped; false once the user has closed the window.
  bool frame() override;
  bool press(int, bool, bool) override { return false; }  // the window has a real keyboard
  void screenshotNextFrame(const std::filesystem::path& png) override;
  int framesRendered() const override { return frames_; }

  bool closeRequested() const;

 private:
  void render(const std::filesystem::path* capture);
  void updateTitle();
  void release();  // everything made so far, in reverse (the destructor, a failed start)

  GLFWwindow* window_ = nullptr;
  ImGuiContext* imgui_ = nullptr;
  bool glfw_ = false, glfw_backend_ = false, gl3_backend_ = false;
  render::GlApi gl_;  // before renderer_: it keeps a reference
  std::unique_ptr<render::SkeletonRenderer> renderer_;
  std::unique_ptr<ui::StudioUi> ui_;
  ui::StudioController& controller_;
  int frames_ = 0;
  std::string title_;
};

}  // namespace xmogen::studio
