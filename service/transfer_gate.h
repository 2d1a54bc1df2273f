#pragma once
// At most N avatar transfers (GetAvatar) send at once, over all peers; the others wait
// their turn (within their deadline). Each sending call holds about two chunks (the read
// one and its serialised copy in the transport), so 100 concurrent callers from 100 hosts
// would otherwise cost ~175 MiB (tests/soak/get_avatar_burst_soak_test.cpp measured it);
// with the gate the cost is N calls' worth, whatever the number of callers.
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>

namespace headcast::service {

class TransferGate {
 public:
  explicit TransferGate(int slots) : free_(slots) {}

  // Waits for a slot; false if `give_up()` turned true first (cancelled, past deadline).
  // slots <= 0 at construction: no limit.
  bool enter(const std::function<bool()>& give_up) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (unlimited_) return true;
    while (free_ == 0) {
      if (give_up()) return false;
      cv_.wait_for(lock, std::chrono::milliseconds(50));  // re-check give_up() meanwhile
    }
    --free_;
    return true;
  }
  void leave() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (unlimited_) return;
      ++free_;
    }
    cv_.notify_one();
  }

  // enter() ... leave() for one scope.
  class Pass {
   public:
    Pass(TransferGate& gate, const std::function<bool()>& give_up)
        : gate_(gate), held_(gate.enter(give_up)) {}
    ~Pass() {
      if (held_) gate_.leave();
    }
    bool held() const { return held_; }
    Pass(const Pass&) = delete;
    Pass& operator=(const Pass&) = delete;

   private:
    TransferGate& gate_;
    bool held_;
  };

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  int free_;
  const bool unlimited_ = free_ <= 0;
};

}  // namespace headcast::service
