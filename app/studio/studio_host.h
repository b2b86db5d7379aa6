// What the studio's scripts and its main loop need of wherever the UI runs: the GLFW window
// (glfw_host.h) or the offscreen ui::HeadlessStudio (offscreen_host.h). A host renders whole
// frames (input -> panels -> drawn) and counts them.
#pragma once

#include <filesystem>

#include "ui/studio_ui.h"

namespace xmogen::studio {

class StudioHost {
 public:
  virtual ~StudioHost() = default;

  virtual ui::StudioUi& ui() = 0;
  // Renders one frame; false when the user closed the window (nothing was rendered).
  virtual bool frame() = 0;
  // Presses a key (GLFW code) with modifiers over the frames it takes; false when this host
  // cannot inject keys (the window takes the user's real keys).
  virtual bool press(int glfw_key, bool ctrl, bool shift) = 0;
  // Renders one more frame and writes it to `png` (throws std::runtime_error on failure).
  virtual void screenshotNextFrame(const std::filesystem::path& png) = 0;
  // Frames rendered so far.
  virtual int framesRendered() const = 0;
};

}  // namespace xmogen::studio
