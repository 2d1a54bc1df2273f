#pragma once
// SourceStats as atomics: read() updates them on the capture thread while the daemon may
// call stats() from another one.
#include <atomic>
#include <cstdint>

#include "capture/frame_source.h"

namespace headcast::capture {

struct StatsCounter {
  std::atomic<uint64_t> delivered{0}, dropped_stale{0}, corrupt{0}, reconnects{0}, timeouts{0};

  SourceStats snapshot() const {
    SourceStats s;
    s.delivered = delivered.load(std::memory_order_relaxed);
    s.dropped_stale = dropped_stale.load(std::memory_order_relaxed);
    s.corrupt = corrupt.load(std::memory_order_relaxed);
    s.reconnects = reconnects.load(std::memory_order_relaxed);
    s.timeouts = timeouts.load(std::memory_order_relaxed);
    return s;
  }
};

}  // namespace headcast::capture
