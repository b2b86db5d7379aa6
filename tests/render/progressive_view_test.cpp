// render/progressive_view.h: a picture drawn a band at a time over several calls is the picture
// drawn whole, the last complete picture stays shown until the new one is done, and a new start
// drops an unfinished picture.
#include "render/progressive_view.h"

#include <catch2/catch.hpp>

#include "render_fixtures.h"

namespace xmogen::render {
namespace {

ViewPicture tigerPicture(int width, int height, float yaw_deg) {
  const ClipScene scene(test::restClip("tiger", 30, 1.0), BodyPlan::kQuadruped);
  ViewPicture p;
  SceneStyle style;
  style.ghosts_before = style.ghosts_after = 1;
  p.scene = scene.at(15, style);
  p.camera.frame(scene.boundsMin(), scene.boundsMax(), static_cast<float>(width) / height);
  p.camera.yaw_deg = yaw_deg;
  p.floor_centre = {0, 0.5f};
  p.floor_radius = 4;
  p.width = width;
  p.height = height;
  return p;
}

double meanDifference(const RgbImage& a, const RgbImage& b) {
  REQUIRE(a.width == b.width);
  REQUIRE(a.height == b.height);
  double total = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) total += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
  return total / a.rgb.size();
}

TEST_CASE("a picture drawn in bands is the picture drawn whole", "[render][progressive]") {
  OffscreenContext& context = test::sharedContext();
  SkeletonRenderer renderer(context.gl());
  renderer.check_errors = true;
  const int w = 203, h = 151;  // odd sizes: the last band is a partial one

  ProgressiveView whole(context.gl());
  CHECK(whole.shown() == nullptr);
  whole.start(tigerPicture(w, h, 30));
  CHECK(whole.advance(renderer, 0));  // all of it at once
  REQUIRE(whole.shown() != nullptr);
  const RgbImage reference = whole.shown()->read();

  ProgressiveView banded(context.gl());
  banded.start(tigerPicture(w, h, 30));
  // 20 rows a call: 8 calls, complete on the last.
  int calls = 0;
  while (!banded.advance(renderer, 20L * w)) {
    ++calls;
    CHECK(banded.shown() == nullptr);
    CHECK(banded.rowsDrawn() == 20 * calls);
    REQUIRE(calls < 20);
  }
  CHECK(calls + 1 == (h + 19) / 20);
  CHECK_FALSE(banded.drawing());
  const RgbImage bands = banded.shown()->read();
  // Bands are scissored draws of the same picture: the same pixels.
  CHECK(meanDifference(bands, reference) < 0.05);
}

TEST_CASE("a band leaves out the instances that cannot touch it and draws the same pixels",
          "[render][progressive]") {
  OffscreenContext& context = test::sharedContext();
  SkeletonRenderer renderer(context.gl());
  renderer.check_errors = true;
  const int w = 203, h = 151;
  const ViewPicture p = tigerPicture(w, h, 30);
  // Thin bands, so that most of them meet only part of the figure, or none of it.
  const auto banded = [&](bool cull, int* fewest, int* most) {
    renderer.cull_to_clip = cull;
    RenderTarget target(context.gl(), w, h, 4);
    target.bind();
    *fewest = 1 << 30;
    *most = 0;
    for (int y = 0; y < h; y += 7) {
      renderer.draw(p.scene, p.camera, 0, 0, w, h, p.floor_centre, p.floor_radius,
                    {0, y, w, std::min(7, h - y)});
      *fewest = std::min(*fewest, renderer.instancesDrawn());
      *most = std::max(*most, renderer.instancesDrawn());
    }
    return target.read();
  };
  int all = 0, all_max = 0, fewest = 0, most = 0;
  const RgbImage every = banded(false, &all, &all_max);
  REQUIRE(all == all_max);  // not culling, every band draws every instance
  REQUIRE(all > 10);
  const RgbImage culled = banded(true, &fewest, &most);
  CHECK(fewest < all / 4);  // the bands above and below the figure draw next to nothing
  CHECK(most < all);        // and no band needs all three figures' bones and joints
  // Left out only what could not touch its band: the same pixels, sample for sample.
  CHECK(meanDifference(culled, every) == 0);

  // A whole draw culls nothing.
  RenderTarget whole(context.gl(), w, h, 4);
  whole.bind();
  renderer.draw(p.scene, p.camera, 0, 0, w, h, p.floor_centre, p.floor_radius, {0, 0, w, h});
  CHECK(renderer.instancesDrawn() == all);
}

TEST_CASE("the last complete picture stays shown until the next is done", "[render][progressive]") {
  OffscreenContext& context = test::sharedContext();
  SkeletonRenderer renderer(context.gl());
  renderer.check_errors = true;
  const int w = 160, h = 120;
  ProgressiveView view(context.gl());
  view.start(tigerPicture(w, h, 30));
  REQUIRE(view.advance(renderer, 0));
  const RgbImage first = view.shown()->read();

  // Another camera: drawn half-way, the first picture is still what shows.
  view.start(tigerPicture(w, h, 120));
  CHECK_FALSE(view.advance(renderer, 60L * w));
  CHECK(view.drawing());
  CHECK(meanDifference(view.shown()->read(), first) == 0);

  // Cancelled, nothing is being drawn and the first picture still shows.
  view.cancel();
  CHECK_FALSE(view.drawing());
  CHECK_FALSE(view.advance(renderer, 0));
  CHECK(meanDifference(view.shown()->read(), first) == 0);

  // A new start drops an unfinished one: what completes is the third picture, whole.
  view.start(tigerPicture(w, h, 120));
  CHECK_FALSE(view.advance(renderer, 60L * w));
  view.start(tigerPicture(w, h, 210));
  CHECK(view.rowsDrawn() == 0);
  while (!view.advance(renderer, 50L * w)) {
  }
  ProgressiveView reference(context.gl());
  reference.start(tigerPicture(w, h, 210));
  REQUIRE(reference.advance(renderer, 0));
  const RgbImage third = view.shown()->read();
  CHECK(meanDifference(third, reference.shown()->read()) < 0.05);
  CHECK(meanDifference(third, first) > 1);  // the camera moved: another picture
}

TEST_CASE("a view going back and forth between two sizes makes each framebuffer once",
          "[render][progressive]") {
  OffscreenContext& context = test::sharedContext();
  SkeletonRenderer renderer(context.gl());
  ProgressiveView view(context.gl());
  // The studio's rhythm: live previews at half resolution, then the take at full, and again.
  for (int round = 0; round < 3; ++round)
    for (const int scale : {2, 2, 1}) {
      view.start(tigerPicture(160 / scale, 120 / scale, 30.0f * round));
      while (!view.advance(renderer, 40L * 160)) {
      }
      REQUIRE(view.shown()->width() == 160 / scale);
      REQUIRE(view.shown()->height() == 120 / scale);
    }
  CHECK(view.targetsMade() <= 3);  // a shown and a drawing target, and one of the other size
  // A third size is made once too, and the two earlier ones are still kept aside.
  view.start(tigerPicture(100, 75, 0));
  REQUIRE(view.advance(renderer, 0));
  const int made = view.targetsMade();
  for (const int scale : {1, 2}) {
    view.start(tigerPicture(160 / scale, 120 / scale, 0));
    REQUIRE(view.advance(renderer, 0));
  }
  CHECK(view.targetsMade() == made);
}

TEST_CASE("the band size follows the measured cost, and a picture takes at most kMaxBands",
          "[render][progressive]") {
  OffscreenContext& context = test::sharedContext();
  SkeletonRenderer renderer(context.gl());
  const int w = 200, h = 150;
  ProgressiveView view(context.gl());
  CHECK(view.msPerMegapixel() == 0);
  CHECK(view.pixelsWithin(3) == ProgressiveView::kFirstBandPixels);
  // A whole draw is not measured (it would wait for the GL for nothing).
  view.start(tigerPicture(w, h, 30));
  REQUIRE(view.advance(renderer, 0));
  CHECK(view.msPerMegapixel() == 0);

  // A budget no band can meet: once measured, the bands are a kMaxBands-th of the picture, no
  // smaller (the first band, before any measurement, is kFirstBandPixels).
  view.start(tigerPicture(w, h, 45));
  while (!view.advanceWithin(renderer, 1e-6)) {
  }
  view.start(tigerPicture(w, h, 60));
  int calls = 1;
  while (!view.advanceWithin(renderer, 1e-6)) {
    ++calls;
    REQUIRE(calls <= 2 * ProgressiveView::kMaxBands);
  }
  CHECK(calls == ProgressiveView::kMaxBands);
  // Measured now: the pixels that fit grow with the budget, in proportion.
  REQUIRE(view.msPerMegapixel() > 0);
  const long one = view.pixelsWithin(1), four = view.pixelsWithin(4);
  CHECK(four == Approx(4.0 * one).epsilon(0.01));
  CHECK(one == Approx(1e6 / view.msPerMegapixel()).epsilon(0.01));
}

}  // namespace
}  // namespace xmogen::render
