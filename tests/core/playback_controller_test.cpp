#include "core/playback_controller.h"

#include <catch2/catch.hpp>

using namespace xmogen;

TEST_CASE("playback: loop wraps, once stops at the end, ping-pong turns at both ends",
          "[playback]") {
  PlaybackController p;
  p.setRange(0, 21);  // 21 frames: 0 .. 1 s at 20 fps
  p.play();
  p.update(0.5);
  CHECK(p.frame() == 10);
  p.update(0.5);
  CHECK(p.frame() == 20);
  p.update(0.05);  // one frame's time later the loop is back at the first frame
  CHECK(p.frame() == 0);
  p.update(3 * 1.05 + 0.25);  // several loops in one long frame
  CHECK(p.frame() == 5);

  p.setMode(LoopMode::kOnce);
  p.seekFrame(15);
  p.update(1.0);
  CHECK(p.frame() == 20);
  CHECK_FALSE(p.playing());
  p.play();  // from the end, play once again from the start
  CHECK(p.frame() == 0);

  p.setMode(LoopMode::kPingPong);
  p.seekFrame(18);
  p.update(0.25);  // 2 frames to the end, 3 back
  CHECK(p.frame() == 17);
  p.update(0.5);  // still going back
  CHECK(p.frame() == 7);
  p.update(0.5);  // past the start and forward again
  CHECK(p.frame() == 3);
}

TEST_CASE("playback: speed, stepping, seeking and ranges stay inside their rules", "[playback]") {
  PlaybackController p;
  p.setRange(10, 50);
  CHECK(p.frame() == 10);  // the playhead moved into the range
  p.setSpeed(2.0);
  p.play();
  p.update(0.5);
  CHECK(p.frame() == 30);
  p.setSpeed(8.0);
  CHECK(p.speed() == PlaybackController::kMaxSpeed);
  p.setSpeed(0.0);
  CHECK(p.speed() == PlaybackController::kMinSpeed);
  p.stepFrames(3);
  CHECK_FALSE(p.playing());
  CHECK(p.frame() == 33);
  p.stepFrames(-100);
  CHECK(p.frame() == 10);
  p.toEnd();
  CHECK(p.frame() == 49);
  p.update(1.0);  // paused: nothing moves
  CHECK(p.frame() == 49);
  p.setRange(0, 20);  // shrinking the range pulls the playhead in
  CHECK(p.frame() == 19);
  p.setRange(5, 5);  // an empty range still has its one frame
  CHECK(p.end() == 6);
  p.play();
  p.update(1.0);
  CHECK(p.frame() == 5);
  CHECK_THROWS_AS(p.setRange(0, 10, 0.0), std::invalid_argument);
}
