#pragma once
// The daemon's frame path, one thread per stage so that no stage waits for a slower one:
//
//   capture  --LatestSlot-->  tracking + selection + sessions  --JobBoard-->  reconstruction
//   (camera or PushFrames)    (face, pose, slots, kiosk logic)               (IncrementalAvatar)
//                                         |                                         |
//                                         +------------> AvatarHub <----------------+
//                                                   (subscribers, poses, sessions)
//
// Kiosk sessions: a session starts on the first frame with a face and ends when no face
// was seen for gone_timeout_s; the next face starts a new session. A finished session's
// avatar is written to out_dir as <session id>.glb (atomically).
#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "capture/frame_source.h"
#include "core/avatar/avatar_topology.h"
#include "core/avatar/incremental_avatar.h"
#include "core/shape/shape_methods.h"
#include "core/tracking/face_tracker.h"
#include "core/tracking/frame_selector.h"
#include "service/avatar_hub.h"
#include "service/avatar_store.h"
#include "service/defaults.h"
#include "service/error_boundary.h"
#include "service/identity_guard.h"
#include "service/job_board.h"
#include "service/push_source.h"

namespace headcast {
class FaceModel;
class LandmarkFitter;
class LiveExpression;
class ShapeMethods;
}  // namespace headcast

namespace headcast::service {

struct PipelineConfig {
  double gone_timeout_s = kDefaultGoneTimeoutS;
  std::string out_dir;  // empty: finished avatars are kept in memory only
  SelectorParams selection;
  TrackerParams tracking;
  // Textures for each version; empty: untextured avatars (the texture pipeline,
  // core/texture, plugs in here).
  AvatarTextureFn texture;
  ShapeMethod method = kDefaultShapeMethod;  // core/shape/shape_methods.h
  // --out-dir retention (service/avatar_store.h; 0: no limit).
  size_t out_max_files = 0;
  uint64_t out_max_bytes = 0;
  // Called from the capture thread when frames stop arriving (false: the camera is gone
  // and no phone pushes) and when they come back (true). The daemon's health service.
  std::function<void(bool)> on_camera_state;
  // How long without any frame before the camera counts as gone.
  std::chrono::milliseconds camera_gone_after{1500};
  // One person per session (service/identity_guard.h); null: no identity checks.
  const LandmarkFitter* identity_fitter = nullptr;
  int identity_check_interval = 3;  // frames between checks of a verified track
  int identity_mismatches = 2;      // consecutive "another person" verdicts that end the session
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
  SessionPtr reset_live();
  SessionPtr finalise_live();

 private:
  void capture_loop();
  void tracking_loop();
  void worker_loop();
  // One pass of each loop: what a thrown exception abandons (one frame, one job).
  void capture_once(bool& reported_end, std::string& last_error);
  void track_frame(const capture::Frame& f, Clock::time_point now);
  void run_job(ReconstructionJob& job, std::string& session,
               std::unique_ptr<IncrementalAvatar>& avatar);
  void finish_session_output(const std::string& session);
  void note_frame_arrival(bool got);

  // Under session_mutex_.
  void start_session_locked();
  SessionPtr end_session_locked(bool discard);
  void handle_frame_locked(const capture::Frame& frame, const TrackedFace& face,
                           Clock::time_point now);
  // Identity (under session_mutex_). check_identity_locked may end the session and start
  // the next; it returns false while the frame's track is not shown to be this session's
  // person (its frames then stay out of the slots).
  bool check_identity_locked(const capture::Frame& frame, const TrackedFace& face);
  bool admit_slot_frame_locked(const SelectedFrame& s);
  void person_changed_locked(const std::string& why, uint64_t track_id);

  // Applies `change` to the session's record and publishes a copy of it.
  template <typename F>
  SessionPtr update_view(const std::string& id, F&& change);

  const FaceModel& model_;
  const ShapeMethods& shape_;
  const AvatarTopology& topology_;
  FaceTracker tracker_;  // tracking thread only
  std::unique_ptr<LiveExpression> expression_;  // solve(): tracking thread; set_identity(): any
  std::unique_ptr<capture::FrameSource> source_;
  AvatarHub& hub_;
  DaemonStats& stats_;
  PipelineConfig config_;

  PushSource push_;
  LatestSlot<capture::Frame> frames_;
  JobBoard jobs_;
  AvatarStore store_;
  ErrorBoundary boundary_;
  std::atomic<bool> running_{false}, worker_running_{false};
  // Camera health (capture thread only).
  Clock::time_point last_frame_at_{};
  bool camera_ok_ = false, camera_state_reported_ = false;
  std::thread capture_thread_, tracking_thread_, worker_thread_;

  // The live session (tracking thread and session-control RPCs).
  std::mutex session_mutex_;
  std::string live_id_;
  FrameSelector selector_;
  AvatarSlots slots_;  // the selector's best frames, with revisions
  Clock::time_point last_face_seen_{}, first_frontal_{};
  PoseSample last_pose_;
  uint64_t session_counter_ = 0;
  std::unique_ptr<IdentityGuard> identity_;
  uint64_t session_track_id_ = 0;
  bool track_unverified_ = false;
  int identity_mismatches_ = 0, frames_since_identity_check_ = 0;

  // Every known session's current view, the source of what the hub publishes.
  std::mutex views_mutex_;
  std::map<std::string, SessionView> views_;
};

}  // namespace headcast::service
