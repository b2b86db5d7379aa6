// The studio with no window (--headless, --bench, tests): ui::HeadlessStudio's offscreen EGL
// framebuffer behind the StudioHost interface the scripts drive.
#pragma once

#include <memory>
#include <string>

#include "app/studio/studio_host.h"
#include "ui/headless_host.h"

namespace xmogen::studio {

class OffscreenHost final : public StudioHost {
 public:
  // Throws std::runtime_error when no offscreen context comes up.
  OffscreenHost(ui::StudioController& controller, int width, int height);
  ~OffscreenHost() override;

  ui::StudioUi& ui() override { return studio_.ui(); }
  ui::HeadlessStudio& studio() { return studio_; }
  // One frame of kFrameDt, drawn to the end (HeadlessStudio::frame waits for the GL).
  bool frame() override;
  bool press(int glfw_key, bool ctrl, bool shift) override;
  void screenshotNextFrame(const std::filesystem::path& png) override;
  int framesRendered() const override { return frames_; }
  // GL_RENDERER, for logs ("llvmpipe (LLVM 15.0.6, 256 bits)").
  std::string glRenderer() const;

  static constexpr double kFrameDt = 1.0 / 60;  // seconds of studio time a frame (fixed)

 private:
  ui::HeadlessStudio studio_;
  int frames_ = 0;
};

}  // namespace xmogen::studio
