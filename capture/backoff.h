#pragma once
// Exponential back-off for reconnecting to a lost camera or stream: retry soon after a
// glitch, then ever more rarely so that an unplugged device does not cost CPU or flood a
// log, and reset once frames flow again.
#include <algorithm>
#include <chrono>

namespace headcast::capture {

class Backoff {
 public:
  using ms = std::chrono::milliseconds;
  explicit Backoff(ms initial = ms(100), ms max = ms(2000)) : initial_(initial), max_(max), next_(initial) {}
  // The delay before the next attempt; each call doubles the following one, up to max.
  ms next() {
    const ms d = next_;
    next_ = std::min(max_, next_ * 2);
    return d;
  }
  void reset() { next_ = initial_; }

 private:
  ms initial_, max_, next_;
};

}  // namespace headcast::capture
