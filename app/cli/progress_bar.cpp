#include "app/cli/progress_bar.h"

#include <unistd.h>

#include <cstdio>

namespace xmogen::cli {

ProgressBar::ProgressBar(std::string label, int total, int first)
    : label_(std::move(label)),
      total_(total),
      first_(first),
      tty_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

void ProgressBar::update(int done) {
  if (!tty_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  drawThrottled(done);
}

void ProgressBar::update(int done, std::string suffix) {
  if (!tty_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  suffix_ = std::move(suffix);
  drawThrottled(done);
}

void ProgressBar::drawThrottled(int done) {
  const auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  draw(done);
}

void ProgressBar::draw(int done) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? (done - first_) / elapsed : 0;
  const double eta = rate > 0 ? (total_ - done) / rate : 0;
  constexpr int kWidth = 30;
  const int filled = total_ > 0 ? kWidth * done / total_ : kWidth;
  std::string bar(filled, '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "\r%s [%s] %d/%d  %.1f/s  ETA %.0f s %s\x1b[K", label_.c_str(), bar.c_str(),
               done, total_, rate, eta, suffix_.c_str());
  std::fflush(stderr);  // \x1b[K clears what a longer earlier suffix left
}

void ProgressBar::finish() {
  if (tty_) {
    std::lock_guard<std::mutex> lock(mutex_);
    draw(total_);
    std::fprintf(stderr, "\n");
  }
}

}  // namespace xmogen::cli
