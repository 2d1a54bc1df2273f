#pragma once
// A mailbox that holds only the newest value: put() replaces what the reader has not
// taken yet. Every hand-off in the daemon that must never make a fast producer wait for a
// slow consumer (capture -> tracking, pipeline -> each subscriber, pose -> each watcher)
// goes through one, so memory stays bounded and the slow side skips values instead.
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>

namespace headcast::service {

template <typename T>
class LatestSlot {
 public:
  // Returns true if it replaced a value nobody took (the caller counts it as skipped).
  bool put(T value) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closed_) return false;
    const bool replaced = value_.has_value();
    value_ = std::move(value);
    ready_.notify_one();
    return replaced;
  }

  // Waits up to timeout for a value; nullopt on timeout or once closed.
  std::optional<T> take(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    ready_.wait_for(lock, timeout, [&] { return value_.has_value() || closed_; });
    std::optional<T> out;
    if (closed_) return out;
    out.swap(value_);
    return out;
  }

  void close() {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    value_.reset();
    ready_.notify_all();
  }

  bool closed() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return closed_;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::optional<T> value_;
  bool closed_ = false;
};

}  // namespace headcast::service
