#pragma once
// Progress on stderr for long commands: a bar redrawn in place (\r) when stderr is a
// terminal; otherwise (a log file, a pipe, CI) a plain line now and then, so that logs
// never fill with carriage-return fragments.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

namespace headcast::cli {

class Progress {
 public:
  // every: how often a line is printed when stderr is not a terminal.
  explicit Progress(std::chrono::seconds every = std::chrono::seconds(5))
      : tty_(isatty(STDERR_FILENO) == 1), every_(every) {}
  bool tty() const { return tty_; }

  // `text` is the whole status ("rendered 40/217 heads"); done and total draw the bar
  // (total 0: no bar, the text only).
  // force: print now even off a terminal (the last state).
  void update(const std::string& text, long done = 0, long total = 0, bool force = false) {
    const auto now = std::chrono::steady_clock::now();
    if (tty_) {
      std::string bar;
      if (total > 0) {
        const int width = 30, filled = static_cast<int>(width * std::min(done, total) / total);
        bar = "[" + std::string(filled, '#') + std::string(width - filled, ' ') + "] ";
      }
      std::fprintf(stderr, "\r\033[K%s%s", bar.c_str(), text.c_str());
      drawn_ = true;
    } else if (force || !printed_ || now - last_ >= every_) {
      std::fprintf(stderr, "%s\n", text.c_str());
      printed_ = true;
      last_ = now;
    }
    std::fflush(stderr);
  }
  // Ends the bar's line (a terminal) so that what follows starts on a fresh one.
  void done() {
    if (tty_ && drawn_) std::fprintf(stderr, "\n");
    drawn_ = false;
  }

 private:
  bool tty_;
  std::chrono::seconds every_;
  bool drawn_ = false, printed_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace headcast::cli
