#include "core/timeline_view.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace xmogen {

void TimelineView::setWidth(double width_px) {
  if (!(width_px > 0) || !std::isfinite(width_px))
    throw std::invalid_argument("TimelineView: expected a width > 0 pixels");
  width_px_ = width_px;
}

void TimelineView::keepRules() {
  frames_visible_ = std::clamp(frames_visible_, kMinFramesVisible, kMaxFramesVisible);
  first_frame_ = std::max(first_frame_, -frames_visible_ / 2);
}

void TimelineView::frameRange(int begin, int end) {
  const double span = std::max(1, end - begin);
  const double margin = 0.05 * span;
  frames_visible_ = span + 2 * margin;
  first_frame_ = begin - margin;
  keepRules();
}

void TimelineView::zoom(double notches, double x_px, bool fine, bool fast) {
  if (!std::isfinite(notches) || !std::isfinite(x_px)) return;
  const double base = fine ? 1.05 : fast ? 2.0 : 1.25;
  const double anchor = xToFrame(x_px);
  frames_visible_ /= std::pow(base, notches);
  keepRules();
  first_frame_ = anchor - x_px / pixelsPerFrame();
  keepRules();
}

void TimelineView::pan(double dx_px) {
  if (!std::isfinite(dx_px)) return;
  first_frame_ -= dx_px / pixelsPerFrame();
  keepRules();
}

FrameSpan TimelineView::dragSelection(double x0_px, double x1_px, int frames) const {
  const double a = xToFrame(std::min(x0_px, x1_px)), b = xToFrame(std::max(x0_px, x1_px));
  if (b - a < 0.5) return {};
  FrameSpan r{static_cast<int>(std::lround(a)), static_cast<int>(std::lround(b))};
  r.begin = std::clamp(r.begin, 0, frames);
  r.end = std::clamp(r.end, 0, frames);
  return r;
}

int TimelineView::tickStep(double min_spacing_px) const {
  for (int decade = 1;; decade *= 10)
    for (int m : {1, 2, 5}) {
      const int step = m * decade;
      if (step * pixelsPerFrame() >= min_spacing_px || step >= 1000000) return step;
    }
}

std::vector<int> TimelineView::ticks(double min_spacing_px) const {
  const int step = tickStep(min_spacing_px);
  std::vector<int> out;
  const int first = static_cast<int>(std::ceil(first_frame_ / step)) * step;
  for (int f = std::max(0, first); f <= first_frame_ + frames_visible_; f += step) out.push_back(f);
  return out;
}

}  // namespace xmogen
