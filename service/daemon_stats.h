#pragma once
// The daemon's counters (GetStats). Atomics: written by the pipeline threads and the RPC
// handlers, read by GetStats, never behind a lock.
#include <atomic>
#include <cstdint>

#include "service/latency_recorder.h"

namespace headcast::service {

struct DaemonStats {
  std::atomic<uint64_t> frames_captured{0}, frames_tracked{0}, frames_dropped{0};
  std::atomic<uint64_t> frames_pushed{0}, frames_rejected{0};
  std::atomic<uint64_t> sessions_started{0}, sessions_finished{0};
  std::atomic<uint64_t> versions_published{0}, reconstructions{0}, jobs_superseded{0};
  std::atomic<uint64_t> updates_sent{0}, versions_skipped{0};
  std::atomic<uint32_t> subscribers{0};
  std::atomic<double> first_mesh_latency_ms{0};
  std::atomic<bool> nats_connected{false};  // --publish: the fleet's NATS (service/nats/)
  std::atomic<uint64_t> nats_outages{0};
  LatencyRecorder update_latency_ms;
};

}  // namespace headcast::service
