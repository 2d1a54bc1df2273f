#pragma once
// Update-latency percentiles over the most recent samples (a ring buffer: a daemon runs
// for weeks, and an operator wants to know how it delivers now, not on average since boot).
#include <algorithm>
#include <mutex>
#include <vector>

namespace headcast::service {

class LatencyRecorder {
 public:
  explicit LatencyRecorder(size_t capacity = 4096) : capacity_(capacity) {}

  void add(double ms) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (samples_.size() < capacity_) {
      samples_.push_back(ms);
    } else {
      samples_[next_] = ms;
      next_ = (next_ + 1) % capacity_;
    }
  }

  // q in [0, 1]; 0 when empty.
  double percentile(double q) const {
    std::vector<double> s;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      s = samples_;
    }
    if (s.empty()) return 0;
    const size_t k = std::min(s.size() - 1, static_cast<size_t>(q * static_cast<double>(s.size() - 1) + 0.5));
    std::nth_element(s.begin(), s.begin() + static_cast<long>(k), s.end());
    return s[k];
  }

 private:
  mutable std::mutex mutex_;
  size_t capacity_;
  size_t next_ = 0;
  std::vector<double> samples_;
};

}  // namespace headcast::service
