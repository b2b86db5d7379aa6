// Where each panel sits (DESIGN §6's picture): prompt and species on the left, history and
// export on the right, the timeline along the bottom above the status bar, the viewport in the
// middle. Fixed, computed from the display size every frame, so a resized window reflows.
#pragma once

#include <algorithm>

namespace xmogen::ui {

struct PanelRect {
  float x = 0, y = 0, w = 0, h = 0;
};

struct PanelLayout {
  PanelRect prompt, species, viewport, timeline, history, exporter, status;
};

inline PanelLayout panelLayout(float width, float height) {
  constexpr float kLeft = 340, kRight = 300, kTimeline = 230, kStatus = 26;
  PanelLayout l;
  const float middle = std::max(120.0f, height - kTimeline - kStatus);
  const float prompt = std::min(250.0f, middle * 0.45f);
  l.prompt = {0, 0, kLeft, prompt};
  l.species = {0, prompt, kLeft, middle - prompt};
  l.viewport = {kLeft, 0, std::max(100.0f, width - kLeft - kRight), middle};
  l.history = {width - kRight, 0, kRight, middle * 0.55f};
  l.exporter = {width - kRight, middle * 0.55f, kRight, middle * 0.45f};
  l.timeline = {0, middle, width, kTimeline};
  l.status = {0, middle + kTimeline, width, kStatus};
  return l;
}

}  // namespace xmogen::ui
