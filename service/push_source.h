#pragma once
// The phone camera of PushFrames: decoded frames handed from the RPC handler to the
// pipeline's capture thread (latest-wins, like every camera source: the tracker wants the
// newest frame, never a queue of old ones).
#include <atomic>
#include <chrono>

#include "capture/frame_source.h"
#include "service/latest_slot.h"

namespace headcast::service {

class PushSource {
 public:
  void push(capture::Frame frame) {
    last_push_us_ = now_us();
    slot_.put(std::move(frame));
  }
  bool read(capture::Frame& out, std::chrono::milliseconds timeout) {
    auto f = slot_.take(timeout);
    if (!f) return false;
    out = std::move(*f);
    return true;
  }
  // A phone counts as the camera while it pushed within `window`.
  bool active(std::chrono::milliseconds window = std::chrono::milliseconds(1000)) const {
    return now_us() - last_push_us_.load() < std::chrono::duration_cast<std::chrono::microseconds>(window).count();
  }
  void close() { slot_.close(); }

 private:
  static int64_t now_us() {
    return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  LatestSlot<capture::Frame> slot_;
  std::atomic<int64_t> last_push_us_{-(int64_t{1} << 40)};
};

}  // namespace headcast::service
