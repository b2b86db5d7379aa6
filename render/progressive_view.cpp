#include "render/progressive_view.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

namespace xmogen::render {

namespace {

// Weight of the newest measurement in the running estimate: a few bands settle it, one slow
// frame (the OS took the core) does not swing it far.
constexpr double kNewWeight = 0.3;

}  // namespace

void ProgressiveView::start(ViewPicture picture) {
  picture.width = std::max(1, picture.width);
  picture.height = std::max(1, picture.height);
  if (!drawing_target_ || drawing_target_->width() != picture.width ||
      drawing_target_->height() != picture.height)
    drawing_target_ = std::make_unique<RenderTarget>(gl_, picture.width, picture.height, samples_);
  pending_ = std::make_unique<ViewPicture>(std::move(picture));
  next_row_ = 0;
}

void ProgressiveView::learn(double ms, long pixels) {
  const double measured = ms / (pixels * 1e-6);
  if (!std::isfinite(measured) || measured <= 0) return;
  ms_per_megapixel_ = ms_per_megapixel_ == 0
                          ? measured
                          : (1 - kNewWeight) * ms_per_megapixel_ + kNewWeight * measured;
}

long ProgressiveView::pixelsWithin(double budget_ms) const {
  if (ms_per_megapixel_ <= 0) return kFirstBandPixels;
  const double pixels = budget_ms / ms_per_megapixel_ * 1e6;
  return static_cast<long>(std::clamp(pixels, 1.0, 1e9));
}

bool ProgressiveView::advanceWithin(SkeletonRenderer& renderer, double budget_ms) {
  if (!pending_) return false;
  const long fewest =
      static_cast<long>(pending_->width) * ((pending_->height + kMaxBands - 1) / kMaxBands);
  return advance(renderer, std::max(fewest, pixelsWithin(budget_ms)), /*measure=*/true);
}

bool ProgressiveView::advance(SkeletonRenderer& renderer, long max_pixels, bool measure) {
  if (!pending_) return false;
  const ViewPicture& p = *pending_;
  const int rows =
      max_pixels <= 0
          ? p.height
          : static_cast<int>(std::clamp<long>((max_pixels + p.width - 1) / p.width, 1, p.height));
  const int y0 = next_row_, y1 = std::min(p.height, next_row_ + rows);
  const auto t0 = std::chrono::steady_clock::now();
  drawing_target_->bind();
  renderer.draw(p.scene, p.camera, 0, 0, p.width, p.height, p.floor_centre, p.floor_radius,
                {0, y0, p.width, y1 - y0});
  drawing_target_->resolve(0, y0, p.width, y1 - y0);
  if (measure) {
    gl_.Finish();
    learn(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(),
          static_cast<long>(p.width) * (y1 - y0));
  }

  next_row_ = y1;
  if (next_row_ < p.height) return false;
  // Complete: it is shown; the old shown target is reused for the next picture.
  std::swap(shown_, drawing_target_);
  pending_.reset();
  next_row_ = 0;
  return true;
}

}  // namespace xmogen::render
