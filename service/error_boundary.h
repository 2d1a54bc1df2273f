#pragma once
// Exceptions stop here. Every thread body and every RPC handler of headcastd runs its
// work through an ErrorBoundary: whatever escapes (headcast::Error, cv::Exception,
// std::bad_alloc from OpenCV, dlib or Eigen on a strange frame, or a non-standard throw)
// is counted, logged once per kind (then rate-limited) and swallowed, so the bad frame or
// request is dropped and the daemon goes on.
#include <atomic>
#include <cstdint>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "capture/capture_log.h"

namespace headcast::service {

class ErrorBoundary {
 public:
  explicit ErrorBoundary(std::atomic<uint64_t>& counter,
                         std::chrono::milliseconds log_interval = std::chrono::seconds(10))
      : counter_(counter), interval_(log_interval) {}

  // Runs f(); returns true if it returned normally, false if it threw (then reported).
  template <typename F>
  bool run(const char* where, F&& f) noexcept {
    try {
      f();
      return true;
    } catch (...) {
      report(where, std::current_exception());
      return false;
    }
  }

  // Counts and logs (rate-limited per `where` and exception type) the exception `e`.
  // Returns the one-line description logged for it: "<type>: <what>".
  std::string report(const char* where, std::exception_ptr e) noexcept;

 private:
  std::atomic<uint64_t>& counter_;
  std::chrono::milliseconds interval_;
  std::mutex mutex_;
  std::map<std::string, std::unique_ptr<capture::RateLimitedLog>> limits_;  // by where + type
};

// "std::bad_alloc: std::bad_alloc", "cv::Exception: ...", "unknown exception".
std::string describe_exception(std::exception_ptr e);

}  // namespace headcast::service
