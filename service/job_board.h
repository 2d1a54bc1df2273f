#pragma once
// Reconstruction jobs waiting for the worker: at most one per session. A job carries the
// session's complete slot state, so a newer job for the same session makes the pending
// one useless and replaces it (latest-wins: a slow reconstruction never delays capture
// and never builds a backlog). Jobs of different sessions are kept in order, so a
// finished session's last job is not lost when the next person steps in.
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <string>

#include "core/avatar/incremental_avatar.h"

namespace headcast::service {

struct ReconstructionJob {
  std::string session_id;
  AvatarSlots slots;
  bool finish = false;   // the session ended: make its last version, then write it
  bool discard = false;  // the session was reset: drop it
  std::chrono::steady_clock::time_point first_frontal{};  // for the first-mesh latency
};

class JobBoard {
 public:
  // Returns true if it replaced a pending job of the same session.
  bool put(ReconstructionJob job) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (ReconstructionJob& j : jobs_)
      if (j.session_id == job.session_id) {
        job.finish = job.finish || j.finish;
        job.discard = job.discard || j.discard;
        j = std::move(job);
        ready_.notify_one();
        return true;
      }
    jobs_.push_back(std::move(job));
    ready_.notify_one();
    return false;
  }

  std::optional<ReconstructionJob> take(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    ready_.wait_for(lock, timeout, [&] { return !jobs_.empty(); });
    if (jobs_.empty()) return std::nullopt;
    ReconstructionJob j = std::move(jobs_.front());
    jobs_.pop_front();
    return j;
  }

  bool empty() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return jobs_.empty();
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<ReconstructionJob> jobs_;
};

}  // namespace headcast::service
