#pragma once
// The daemon's frame path, one thread per stage so that no stage waits for a slower one:
//
//   capture  --LatestSlot-->  tracking  ------------JobBoard----------->  reconstruction
//   (camera or PushFrames)    (FaceTracker, LiveExpression,               (ReconstructionWorker:
//                              SessionController: sessions, slots,         IncrementalAvatar,
//                              identity, guidance)                         then SessionArchive)
//                                   |                                            |
//                                   +-----------------> AvatarHub <--------------+
//                                              (session records, subscribers, poses)
//
// Pipeline owns the three threads and the capture loop (camera health included) and
// wires the parts; each part does one job (see its header).
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "capture/frame_source.h"
#include "core/avatar/avatar_topology.h"
#include "core/tracking/face_tracker.h"
#include "service/avatar_hub.h"
#include "service/error_boundary.h"
#include "service/latest_slot.h"
#include "service/push_source.h"
#include "service/reconstruction_worker.h"
#include "service/session_archive.h"
#include "service/session_controller.h"

namespace headcast {
class FaceModel;
class LandmarkFitter;
class LiveExpression;
class ShapeMethods;
}  // namespace headcast

namespace headcast::service {

struct PipelineConfig {
  SessionRules sessions;              // who is in front of the camera (session_controller.h)
  TrackerParams tracking;
  ReconstructionConfig reconstruction;  // shape method and textures (reconstruction_worker.h)
  AvatarStoreConfig store;            // --out-dir and its retention (avatar_store.h)
  // Called from the capture thread when frames stop arriving (false: the camera is gone
  // and no phone pushes) and when they come back (true). The daemon's health service.
  std::function<void(bool)> on_camera_state;
  // How long without any frame before the camera counts as gone.
  std::chrono::milliseconds camera_gone_after{1500};
};

class Pipeline {
 public:
  using Clock = std::chrono::steady_clock;
  // Keeps references to everything but the detector and the source, which it owns.
  Pipeline(const FaceModel& model, const ShapeMethods& shape, const AvatarTopology& topology,
           std::unique_ptr<LandmarkDetector> detector, std::unique_ptr<capture::FrameSource> source,
           AvatarHub& hub, DaemonStats& stats, PipelineConfig config);
  ~Pipeline();

  void start();
  // Stops capture and tracking, finishes the live session (its avatar is written) and
  // waits for the reconstruction worker to drain.
  void stop();

  PushSource& push_source() { return push_; }
  std::string source_description() const { return source_->describe(); }

  // Session control. Both return the session's new view, or null when none is live.
  // The record says "discarded" before the call returns: the worker, which may still be
  // busy with the session's last shape or texture, gets to the reset later.
  SessionPtr reset_live() {
    const SessionPtr s = sessions_.reset_live();
    return s ? archive_.discard(s->id) : s;
  }
  SessionPtr finalise_live() { return sessions_.finalise_live(); }

 private:
  void capture_loop();
  void tracking_loop();
  // One pass of each loop: what a thrown exception abandons (one frame).
  void capture_once(bool& reported_end, std::string& last_error);
  void track_frame(const capture::Frame& f, Clock::time_point now);
  void note_frame_arrival(bool got);

  FaceTracker tracker_;                         // tracking thread only
  std::unique_ptr<LiveExpression> expression_;  // solve(): tracking thread; set_identity(): any
  std::unique_ptr<capture::FrameSource> source_;
  AvatarHub& hub_;
  DaemonStats& stats_;
  const std::function<void(bool)> on_camera_state_;
  const std::chrono::milliseconds camera_gone_after_;

  PushSource push_;
  LatestSlot<capture::Frame> frames_;
  SessionArchive archive_;
  ReconstructionWorker worker_;
  SessionController sessions_;
  ErrorBoundary boundary_;
  std::atomic<bool> running_{false};
  // Camera health (capture thread only).
  Clock::time_point last_frame_at_{};
  bool camera_ok_ = false, camera_state_reported_ = false;
  std::thread capture_thread_, tracking_thread_;
};

}  // namespace headcast::service
