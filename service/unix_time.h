#pragma once
// Wall-clock stamps for session records and published versions (what clients compare with
// their own clocks); durations inside the daemon use steady_clock.
#include <chrono>
#include <cstdint>

namespace headcast::service {

inline int64_t unix_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
inline int64_t unix_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace headcast::service
