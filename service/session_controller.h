#pragma once
// Who is in front of the kiosk camera, and what the booth does about it:
//   * a session starts on the first frame with a face and ends when no face was seen for
//     gone_timeout_s, or when another person stepped in (IdentityGuard);
//   * the session's slots: the selector's best frontal and ±30 degree frames; each
//     improvement becomes a reconstruction job carrying all slots;
//   * what the person should do next (guidance), in the session's record.
// Runs on the tracking thread; the session-control RPCs (reset, finalise) and the
// reconstruction worker (a new shape for live expression) come in from theirs, so every
// entry point takes the one mutex.
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "capture/frame_source.h"
#include "core/expression/live_expression.h"
#include "core/tracking/face_tracker.h"
#include "core/tracking/frame_selector.h"
#include "service/avatar_hub.h"
#include "service/defaults.h"
#include "service/identity_guard.h"
#include "service/reconstruction_worker.h"

namespace headcast {
class FaceModel;
class LandmarkFitter;
}  // namespace headcast

namespace headcast::service {

struct SessionRules {
  double gone_timeout_s = kDefaultGoneTimeoutS;
  SelectorParams selection;
  // One person per session (service/identity_guard.h); null: no identity checks.
  const LandmarkFitter* identity_fitter = nullptr;
  int identity_check_interval = 3;  // frames between checks of a verified track
  int identity_mismatches = 2;      // consecutive "another person" verdicts that end the session
};

class SessionController {
 public:
  using Clock = std::chrono::steady_clock;
  // Keeps references to everything it is given. focal_px: the tracker's (TrackerParams), so
  // that the identity checks see the frames through the same camera.
  SessionController(const FaceModel& model, SessionRules rules, double focal_px, AvatarHub& hub,
                    ReconstructionWorker& worker, LiveExpression& expression, DaemonStats& stats);
  ~SessionController();

  // One tracked frame (found or not) and its expression weights: returns the pose sample
  // to publish, with the live session's id.
  PoseSample on_frame(const capture::Frame& frame, const TrackedFace& face,
                      std::vector<float> weights, Clock::time_point now);
  // No frame came: a session whose face has been gone for gone_timeout_s ends.
  void on_no_frame(Clock::time_point now);

  // Session control. Each returns the session's record, or null when none is live.
  SessionPtr reset_live();     // discarded: nothing is written
  SessionPtr finalise_live();  // finished now: its avatar is made and written

  // The worker made a new shape of `session`: live expression uses it while that session is live.
  void new_shape(const std::string& session, std::shared_ptr<const std::vector<float>> vertices_cm,
                 std::optional<LiveExpression::NeutralFrame> neutral);

 private:
  // Everything below runs under mutex_.
  void handle_frame_locked(const capture::Frame& frame, const TrackedFace& face,
                           Clock::time_point now);
  void start_session_locked();
  SessionPtr end_session_locked(bool discard);
  // check_identity_locked may end the session and start the next; it returns false while
  // the frame's track is not shown to be this session's person (its frames then stay out
  // of the slots).
  bool check_identity_locked(const capture::Frame& frame, const TrackedFace& face);
  bool admit_slot_frame_locked(const SelectedFrame& s);
  void person_changed_locked(const std::string& why, uint64_t track_id);
  void publish_slots_locked(const std::vector<uint64_t>& entered,
                            const std::vector<int>& changed_slots);
  bool face_gone_locked(Clock::time_point now) const;

  const SessionRules rules_;
  AvatarHub& hub_;
  ReconstructionWorker& worker_;
  LiveExpression& expression_;
  DaemonStats& stats_;

  std::mutex mutex_;
  std::string live_id_;  // empty: nobody in front of the camera
  FrameSelector selector_;
  AvatarSlots slots_;  // the selector's best frames, with revisions
  Clock::time_point last_face_seen_{}, first_frontal_{};
  PoseSample last_pose_;
  uint64_t session_counter_ = 0;
  std::unique_ptr<IdentityGuard> identity_;
  uint64_t session_track_id_ = 0;
  bool track_unverified_ = false;
  int identity_mismatches_ = 0, frames_since_identity_check_ = 0;
};

}  // namespace headcast::service
