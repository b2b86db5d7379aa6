#include "core/playback_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace xmogen {

void PlaybackController::setRange(int begin, int end, double fps) {
  if (!(fps > 0)) throw std::invalid_argument("PlaybackController: expected fps > 0");
  begin_ = std::max(0, begin);
  end_ = std::max(begin_ + 1, end);
  fps_ = fps;
  time_s_ = std::clamp(time_s_, first(), last());
}

void PlaybackController::play() {
  // Playing once from the last frame starts over, as every player does.
  if (mode_ == LoopMode::kOnce && time_s_ >= last()) time_s_ = first();
  playing_ = true;
}

void PlaybackController::setSpeed(double speed) {
  speed_ = std::isfinite(speed) ? std::clamp(speed, kMinSpeed, kMaxSpeed) : 1.0;
}

void PlaybackController::update(double dt_s) {
  if (!playing_ || !(dt_s > 0) || !std::isfinite(dt_s)) return;
  const double span = last() - first();
  if (span <= 0) return;
  const double step = dt_s * speed_;
  switch (mode_) {
    case LoopMode::kOnce:
      time_s_ += step;
      if (time_s_ >= last()) {
        time_s_ = last();
        playing_ = false;
      }
      break;
    case LoopMode::kLoop: {
      // The loop closes from the last frame back to the first in one frame's time.
      const double period = span + 1.0 / fps_;
      time_s_ = first() + std::fmod(time_s_ - first() + step, period);
      time_s_ = std::min(time_s_, last());
      break;
    }
    case LoopMode::kPingPong: {
      // Position on a there-and-back path of length 2 * span.
      double u = (direction_ > 0 ? time_s_ - first() : 2 * span - (time_s_ - first())) + step;
      u = std::fmod(u, 2 * span);
      direction_ = u <= span ? 1 : -1;
      time_s_ = first() + (u <= span ? u : 2 * span - u);
      break;
    }
  }
}

int PlaybackController::frame() const {
  // A small epsilon: time_s of frame k computed as k / fps must give k back.
  const int f = static_cast<int>(std::floor(time_s_ * fps_ + 1e-6));
  return std::clamp(f, begin_, end_ - 1);
}

void PlaybackController::seekFrame(int frame) {
  time_s_ = std::clamp(frame, begin_, end_ - 1) / fps_;
}

void PlaybackController::stepFrames(int n) {
  pause();
  seekFrame(frame() + n);
}

}  // namespace xmogen
