// A one-line progress bar on stderr with rate and ETA; redraws at most 10 times a second and
// only when stderr is a terminal (logs get one final line instead).
#pragma once

#include <chrono>
#include <mutex>
#include <string>

namespace xmogen::cli {

class ProgressBar {
 public:
  ProgressBar(std::string label, int total);
  void update(int done);  // thread-safe
  void finish();

 private:
  void draw(int done);
  std::string label_;
  int total_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mutex_;
};

}  // namespace xmogen::cli
