#pragma once
// Durations of the soak tests: the short form (CI, about 2 minutes for all three) unless
// HEADCAST_SOAK_FULL=1 (scripts/soak.sh: 10 minutes of churn).
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

namespace headcast::soak {

inline bool full() {
  const char* v = std::getenv("HEADCAST_SOAK_FULL");
  return v != nullptr && std::string(v) == "1";
}

// Resident memory of this process, in MiB (/proc/self/statm).
inline double rss_mib() {
  std::ifstream in("/proc/self/statm");
  uint64_t size = 0, resident = 0;
  in >> size >> resident;
  return static_cast<double>(resident) * 4096.0 / (1024.0 * 1024.0);
}

}  // namespace headcast::soak
