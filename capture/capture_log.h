#pragma once
// Where capture/ reports what it refuses or recovers from. capture/ has no log of its own
// (the daemon and the CLI format logs differently), so it hands each line to a sink the
// program installs; without one, lines go to stderr with a "headcast capture:" prefix.
// Library messages (libjpeg's "Corrupt JPEG data: ...") travel through here too, never
// raw to stderr.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace headcast::capture {

enum class CaptureLogLevel { kInfo, kWarn };
using CaptureLogSink = void (*)(CaptureLogLevel level, const std::string& line);

// Thread-safe; nullptr restores the stderr default.
void set_capture_log_sink(CaptureLogSink sink);
void capture_log(CaptureLogLevel level, const std::string& line);

// "Logged once per kind with a rate limit": the first event of a kind is logged at once,
// later ones at most once per `interval`, with the number that were not logged since.
// A hostile client sending a bad frame 60 times a second leaves one line per interval.
class RateLimitedLog {
 public:
  explicit RateLimitedLog(std::chrono::milliseconds interval = std::chrono::seconds(10))
      : interval_(interval) {}
  // Returns true (and fills `suppressed` with the events not logged since the last line)
  // when this event should be logged now.
  bool should_log(uint64_t& suppressed);

 private:
  using Clock = std::chrono::steady_clock;
  std::mutex mutex_;
  std::chrono::milliseconds interval_;
  bool logged_any_ = false;
  Clock::time_point last_{};
  uint64_t suppressed_ = 0;
};

}  // namespace headcast::capture
