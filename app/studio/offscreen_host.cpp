#include "app/studio/offscreen_host.h"

#include "core/png_writer.h"

namespace xmogen::studio {

OffscreenHost::OffscreenHost(ui::StudioController& controller, int width, int height)
    : studio_(controller, width, height) {}

OffscreenHost::~OffscreenHost() = default;

bool OffscreenHost::frame() {
  studio_.frame(kFrameDt);  // returns once the GL has drawn it
  ++frames_;
  return true;
}

bool OffscreenHost::press(int glfw_key, bool ctrl, bool shift) {
  studio_.press(glfw_key, ctrl, shift);
  frames_ += 2;  // HeadlessStudio::press renders the press and the release
  return true;
}

void OffscreenHost::screenshotNextFrame(const std::filesystem::path& png) {
  frame();
  writePng(png, studio_.screenshot());
}

std::string OffscreenHost::glRenderer() const { return studio_.glDescription(); }

}  // namespace xmogen::studio
