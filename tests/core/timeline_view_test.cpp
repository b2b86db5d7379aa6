#include "core/timeline_view.h"

#include <catch2/catch.hpp>

using namespace xmogen;

TEST_CASE("timeline view: zoom keeps the frame under the mouse, Ctrl finer, Shift faster",
          "[timeline]") {
  TimelineView v;
  v.setWidth(1000);
  v.frameRange(0, 200);
  CHECK(v.frameToX(0) > 0);  // a margin before the first frame
  CHECK(v.frameToX(200) < 1000);
  const double x = 700, under = v.xToFrame(x);
  const double before = v.framesVisible();
  v.zoom(1, x, false, false);
  CHECK(v.framesVisible() == Approx(before / 1.25));
  CHECK(v.xToFrame(x) == Approx(under));
  v.zoom(1, x, true, false);
  CHECK(v.framesVisible() == Approx(before / 1.25 / 1.05));
  v.zoom(-1, x, false, true);
  CHECK(v.framesVisible() == Approx(before / 1.25 / 1.05 * 2));
  CHECK(v.xToFrame(x) == Approx(under));
  // Zoom is bounded both ways.
  v.zoom(100, x, false, true);
  CHECK(v.framesVisible() == TimelineView::kMinFramesVisible);
  v.zoom(-100, x, false, true);
  CHECK(v.framesVisible() == TimelineView::kMaxFramesVisible);
}

TEST_CASE("timeline view: pan follows the mouse, drag selects frames, ticks are round",
          "[timeline]") {
  TimelineView v;
  v.setWidth(800);
  v.frameRange(0, 100);
  const double f = v.xToFrame(400);
  v.pan(80);  // content moves right with the mouse
  CHECK(v.xToFrame(480) == Approx(f));
  v.pan(1e6);  // never more than half a screen before frame 0
  CHECK(v.firstFrame() == Approx(-v.framesVisible() / 2));

  v.frameRange(0, 100);
  const FrameSpan r = v.dragSelection(v.frameToX(60), v.frameToX(20), 100);
  CHECK(r.begin == 20);
  CHECK(r.end == 60);
  CHECK(v.dragSelection(v.frameToX(30), v.frameToX(30.2), 100).empty());  // a click
  const FrameSpan clamped = v.dragSelection(v.frameToX(-10), v.frameToX(150), 100);
  CHECK(clamped.begin == 0);
  CHECK(clamped.end == 100);

  // 110 frames over 800 px: 7.3 px per frame; ticks at least 60 px apart are every 10 frames.
  CHECK(v.tickStep(60) == 10);
  const auto ticks = v.ticks(60);
  REQUIRE(!ticks.empty());
  CHECK(ticks.front() == 0);
  for (size_t i = 1; i < ticks.size(); ++i) CHECK(ticks[i] - ticks[i - 1] == 10);
  CHECK(ticks.back() == 100);
  CHECK_THROWS_AS(v.setWidth(0), std::invalid_argument);
}
