// Playback of a range of frames (ozz-animation's PlaybackController, kept apart from any UI so
// tests drive it): time, play / pause, speed, once / loop / ping-pong, stepping by frames.
//
// Validity rules, kept by every member:
//  1. the range is [begin, end) frames with end > begin (an empty clip plays frame 0 only);
//  2. time_s lies in [begin / fps, end / fps): frame() is always a frame of the range (looping,
//     the last frame stays on screen for a frame's time before the first comes back);
//  3. 0.25 <= speed <= 2 (a speed outside is clamped).
#pragma once

namespace xmogen {

enum class LoopMode { kOnce, kLoop, kPingPong };

class PlaybackController {
 public:
  static constexpr double kMinSpeed = 0.25, kMaxSpeed = 2.0;

  // Frames [begin, end) at `fps` frames per second; the playhead moves inside the new range.
  void setRange(int begin, int end, double fps = 20.0);
  int begin() const { return begin_; }
  int end() const { return end_; }

  // Advances by dt_s seconds of wall time times the speed, when playing.
  void update(double dt_s);

  void play();
  void pause() { playing_ = false; }
  void togglePlay() { playing_ ? pause() : play(); }
  bool playing() const { return playing_; }

  void setSpeed(double speed);
  double speed() const { return speed_; }
  void setMode(LoopMode mode) { mode_ = mode; }
  LoopMode mode() const { return mode_; }

  // The frame under the playhead (nearest frame at or before time_s).
  int frame() const;
  double timeSeconds() const { return time_s_; }
  // Moves the playhead to `frame` (clamped into the range); keeps playing or paused.
  void seekFrame(int frame);
  // Steps n frames (negative: back), clamped, and pauses: the Left / Right keys.
  void stepFrames(int n);
  void toStart() { seekFrame(begin_); }
  void toEnd() { seekFrame(end_ - 1); }

 private:
  double first() const { return begin_ / fps_; }
  double last() const { return (end_ - 1) / fps_; }

  int begin_ = 0, end_ = 1;
  double fps_ = 20.0;
  double time_s_ = 0;
  double speed_ = 1.0;
  int direction_ = 1;  // ping-pong: +1 forward, -1 backward
  bool playing_ = false;
  LoopMode mode_ = LoopMode::kLoop;
};

}  // namespace xmogen
