#pragma once
// The daemon's counters (GetStats, and --metrics in Prometheus text). Atomics: written by
// the pipeline threads and the RPC handlers, read by GetStats, never behind a lock.
// docs/OPERATIONS.md says what each one means and which alerts are worth setting.
#include <atomic>
#include <cstdint>

#include "capture/frame_decode.h"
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

  // Robustness (issue 13).
  capture::DecodeCounts push_refusals;  // PushFrames frames refused by the decoder, by reason
  std::atomic<uint64_t> exceptions_caught{0};     // exceptions stopped at a thread or RPC boundary
  std::atomic<uint64_t> avatar_writes_failed{0};  // GLB writes to --out-dir that failed (retried)
  std::atomic<uint64_t> avatars_written{0};
  std::atomic<uint64_t> avatars_pruned{0};         // removed by the --out-dir retention limits
  std::atomic<uint64_t> temp_files_removed{0};     // left by a killed write, removed at start-up
  std::atomic<uint64_t> avatar_writes_pending{0};  // finished avatars not yet on disk
  std::atomic<uint64_t> requests_invalid{0};       // ids or strings refused before use
  std::atomic<uint64_t> streams_refused{0};        // over a per-peer concurrent-stream limit
  std::atomic<uint64_t> camera_losses{0};          // times the camera went away
  std::atomic<bool> camera_ok{false};              // frames arriving (health: SERVING)
  std::atomic<uint64_t> person_changes{0};  // sessions ended because another person stepped in
  std::atomic<uint64_t> slot_frames_other_person{0};  // slot candidates refused as another person
};

}  // namespace headcast::service
