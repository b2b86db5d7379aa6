// The timeline's view: which frames are visible across how many pixels, and the interactions
// users know from Tracy and every DAW: the wheel zooms about the mouse (Ctrl finer, Shift
// faster), right-drag pans, a drag on the ruler selects a range of frames. Pure arithmetic, no UI:
// the timeline panel draws from it and tests drive it.
//
// Validity rules, kept by every member:
//  1. width_px > 0;
//  2. kMinFramesVisible <= frames_visible <= kMaxFramesVisible;
//  3. first_frame >= -frames_visible / 2 (the view may run half a screen before frame 0, no more).
#pragma once

#include <vector>

namespace xmogen {

struct FrameSpan {
  int begin = 0, end = 0;  // frames, end exclusive
  bool empty() const { return end <= begin; }
};

class TimelineView {
 public:
  static constexpr double kMinFramesVisible = 8, kMaxFramesVisible = 20 * 60 * 30;  // 30 min

  void setWidth(double width_px);
  double width() const { return width_px_; }
  double firstFrame() const { return first_frame_; }
  double framesVisible() const { return frames_visible_; }
  double pixelsPerFrame() const { return width_px_ / frames_visible_; }

  double frameToX(double frame) const { return (frame - first_frame_) * pixelsPerFrame(); }
  double xToFrame(double x_px) const { return first_frame_ + x_px / pixelsPerFrame(); }

  // Shows frames [begin, end) with a small margin on each side (the "frame the clip" action).
  void frameRange(int begin, int end);

  // One wheel notch (`notches` > 0 zooms in) about the pixel x_px, which keeps showing the same
  // frame unless rule 3 stops the view (zooming out near frame 0). A notch is x1.25; with Ctrl
  // (fine) x1.05, with Shift (fast) x2. Non-finite input is ignored, here and in pan.
  void zoom(double notches, double x_px, bool fine, bool fast);

  // A right-drag by dx_px pixels: the content follows the mouse.
  void pan(double dx_px);

  // A drag on the ruler from x0 to x1 (either order) selects the frames it covers, clamped to
  // [0, frames): a click without a drag (under half a frame) selects nothing.
  FrameSpan dragSelection(double x0_px, double x1_px, int frames) const;

  // Ruler ticks: a step of 1, 2, 5, 10, 20, 50, ... frames with at least min_spacing_px between
  // ticks, and the frames of the visible ticks.
  int tickStep(double min_spacing_px = 60) const;
  std::vector<int> ticks(double min_spacing_px = 60) const;

 private:
  void keepRules();

  double width_px_ = 800;
  double first_frame_ = 0;
  double frames_visible_ = 200;
};

}  // namespace xmogen
