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
  if (span <= 0) {
    if (mode_ == LoopMode::kOnce) playing_ = false;
    return;
  }
  const double step = dt_s * speed_;
  const double hold = 1.0 / fps_;  // how long each frame, the ends included, stays on screen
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
      time_s_ = first() + std::fmod(time_s_ - first() + step, span + hold);
      break;
    }
    case LoopMode::kPingPong: {
      // Position u on a there-and-back path: forward over [0, span + hold) (the last frame held
      // for `hold`), then back over the same length (the first frame held likewise).
      const double half = span + hold;
      double u = direction_ > 0 ? time_s_ - first() : half + (last() - time_s_);
      u = std::fmod(u + step, 2 * half);
      direction_ = u < half ? 1 : -1;
      time_s_ = u < half ? first() + std::min(u, span) : last() - std::min(u - half, span);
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
