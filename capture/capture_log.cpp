#include "capture/capture_log.h"

#include <cstdio>

namespace headcast::capture {
namespace {
std::atomic<CaptureLogSink> g_sink{nullptr};
}  // namespace

void set_capture_log_sink(CaptureLogSink sink) { g_sink = sink; }

void capture_log(CaptureLogLevel level, const std::string& line) {
  if (CaptureLogSink sink = g_sink.load()) {
    sink(level, line);
    return;
  }
  std::fprintf(stderr, "headcast capture %s: %s\n",
               level == CaptureLogLevel::kWarn ? "warning" : "info", line.c_str());
}

bool RateLimitedLog::should_log(uint64_t& suppressed) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto now = Clock::now();
  if (logged_any_ && now - last_ < interval_) {
    ++suppressed_;
    return false;
  }
  logged_any_ = true;
  last_ = now;
  suppressed = suppressed_;
  suppressed_ = 0;
  return true;
}

}  // namespace headcast::capture
