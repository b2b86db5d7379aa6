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
  p.update(0.25);  // 2 frames to the end, the end held 1 frame, 2 back
  CHECK(p.frame() == 18);
  p.update(0.5);  // still going back
  CHECK(p.frame() == 8);
  p.update(0.5);  // past the start (held a frame) and forward again
  CHECK(p.frame() == 1);
}

// At display rates a frame update is shorter than a motion frame: the loop must still wrap.
TEST_CASE("playback: loops and ping-pongs at 60 Hz updates show every end frame", "[playback]") {
  for (LoopMode mode : {LoopMode::kLoop, LoopMode::kPingPong}) {
    PlaybackController p;
    p.setRange(0, 21);
    p.setMode(mode);
    p.play();
    int wraps = 0, last_shown = 0, prev = 0;
    for (int tick = 0; tick < 60 * 5; ++tick) {
      p.update(1.0 / 60);
      if (p.frame() == 20) ++last_shown;
      if (mode == LoopMode::kLoop && p.frame() < prev) ++wraps;
      prev = p.frame();
    }
    INFO("mode " << int(mode));
    if (mode == LoopMode::kLoop) CHECK(wraps >= 4);  // 5 s of a 1.05 s loop
    CHECK(last_shown >= 4 * 2);  // the last frame stays a frame's time (3 ticks) per pass
  }
  // Once on a one-frame clip finishes at once.
  PlaybackController single;
  single.setRange(0, 1);
  single.setMode(LoopMode::kOnce);
  single.play();
  single.update(0.1);
  CHECK_FALSE(single.playing());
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
