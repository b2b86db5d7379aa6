// A one-line progress bar on stderr with rate and ETA; redraws at most 10 times a second and
// only when stderr is a terminal (logs get one final line instead). Training shows its running
// losses after the ETA (the suffix) and, after a resume, counts its rate from the first step.
#pragma once

#include <chrono>
#include <mutex>
#include <string>

namespace xmogen::cli {

class ProgressBar {
 public:
  // `first`: the count already done when the bar starts (a resumed run), left out of the rate.
  ProgressBar(std::string label, int total, int first = 0);
  void update(int done);  // thread-safe
  void update(int done, std::string suffix);
  void finish();

 private:
  void drawThrottled(int done);  // mutex_ held
  void draw(int done);
  std::string label_;
  int total_;
  int first_;
  std::string suffix_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mutex_;
};

}  // namespace xmogen::cli
