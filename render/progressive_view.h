// A 3-D view kept in its own framebuffer until what it shows changes, whose next picture can be
// drawn a band of rows at a time over several frames while the last complete one keeps showing.
// With software GL on a few cores, a whole redraw in one frame is what makes a frame slow when
// a generation takes a core (a new live-preview picture each sampler iteration); spread over
// frames, no frame pays for all of it. How many rows fit a frame's budget is learnt from the
// time each band took to finish (glFinish: llvmpipe's timer queries count only part of its
// work): on a GPU a picture takes one band, on llvmpipe several.
#pragma once

#include <memory>
#include <vector>

#include "render/orbit_camera.h"
#include "render/render_target.h"
#include "render/skeleton_renderer.h"
#include "render/skeleton_scene.h"

namespace xmogen::render {

// Everything one picture needs, held by value: the scene it came from may be gone (a newer live
// preview) before the picture is finished.
struct ViewPicture {
  SceneFrame scene;
  OrbitCamera camera;
  glm::vec2 floor_centre{0, 0};
  float floor_radius = 6;
  int width = 1, height = 1;  // pixels of the picture (it is scaled to the viewport)
};

class ProgressiveView {
 public:
  // The context that owns `gl` must be current whenever a method is called.
  explicit ProgressiveView(const GlApi& gl, int samples = 4) : gl_(gl), samples_(samples) {}

  // Starts drawing `picture`, dropping one not finished.
  void start(ViewPicture picture);
  // Drops the picture being drawn (the shown one stays).
  void cancel() {
    pending_.reset();
    next_row_ = 0;
  }
  // True while a started picture is not complete.
  bool drawing() const { return static_cast<bool>(pending_); }
  // Draws more of the picture being drawn: rows covering at least `max_pixels` pixels (at least
  // one row), or all of it when max_pixels <= 0. When it is complete it becomes the shown one
  // and this returns true. Changes the framebuffer bindings: bind yours again after it.
  // Only a measured band waits for the GL to finish it (to learn its cost).
  bool advance(SkeletonRenderer& renderer, long max_pixels, bool measure = false);
  // The same, with as many rows as the learnt cost says fit in `budget_ms` (measured), but never
  // fewer than a kMaxBands-th of the picture: a picture is complete within kMaxBands calls even
  // when a band's fixed cost (the floor, and the bones that reach into it) exceeds the budget.
  bool advanceWithin(SkeletonRenderer& renderer, double budget_ms);
  // Pixels that fit in budget_ms by the times measured so far (kFirstBandPixels before the
  // first measurement).
  long pixelsWithin(double budget_ms) const;
  // Milliseconds per million pixels drawn (to the end), learnt so far; 0 before the first.
  double msPerMegapixel() const { return ms_per_megapixel_; }

  // The last complete picture (resolved), nullptr before the first.
  const RenderTarget* shown() const { return shown_.get(); }
  // Rows of the pending picture drawn so far (tests).
  int rowsDrawn() const { return next_row_; }
  // Framebuffers made so far: one per picture size, targets of other sizes are kept aside
  // (kMaxSpares of them) for when the view goes back to that size (tests).
  int targetsMade() const { return targets_made_; }

  // A band's size before anything was measured: small enough for software GL's frame budget.
  static constexpr long kFirstBandPixels = 20000;
  static constexpr int kMaxBands = 8;
  static constexpr size_t kMaxSpares = 2;

 private:
  void learn(double ms, long pixels);

  const GlApi& gl_;
  int samples_;
  std::unique_ptr<RenderTarget> shown_, drawing_target_;
  std::vector<std::unique_ptr<RenderTarget>> spares_;  // newest first
  int targets_made_ = 0;
  std::unique_ptr<ViewPicture> pending_;
  int next_row_ = 0;  // rows from the bottom (GL's origin) already drawn
  double ms_per_megapixel_ = 0;
};

}  // namespace xmogen::render
