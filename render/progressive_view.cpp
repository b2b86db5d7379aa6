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
  const auto fits = [&](const std::unique_ptr<RenderTarget>& t) {
    return t && t->width() == picture.width && t->height() == picture.height;
  };
  if (!fits(drawing_target_)) {
    // The studio's view goes back and forth between two sizes (a generation's live preview at
    // half resolution, the take that lands at full): a target of the other size is kept aside
    // rather than made again, since making one (a multisampled colour and depth buffer of some
    // 20 MB with software GL) costs a frame's budget by itself.
    const auto spare = std::find_if(spares_.begin(), spares_.end(), fits);
    std::unique_ptr<RenderTarget> target;
    if (spare != spares_.end()) {
      target = std::move(*spare);
      spares_.erase(spare);
    } else {
      target = std::make_unique<RenderTarget>(gl_, picture.width, picture.height, samples_);
      ++targets_made_;
    }
    if (drawing_target_) spares_.insert(spares_.begin(), std::move(drawing_target_));
    if (spares_.size() > kMaxSpares) spares_.resize(kMaxSpares);  // the oldest go
    drawing_target_ = std::move(target);
  }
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
