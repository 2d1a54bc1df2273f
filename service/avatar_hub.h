#pragma once
// Where the pipeline's results meet the RPC handlers: the sessions (live and recently
// finished), each one's latest published avatar, and the subscribers and pose watchers.
//
// Publishing never waits for a subscriber: each subscriber owns ONE LatestSlot that the
// hub overwrites with the newest session view, and the subscriber's own RPC thread writes
// to the network at its own pace. A slow client therefore skips versions (counted), and
// memory per subscriber is one pointer.
#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/avatar/avatar_version.h"
#include "service/daemon_stats.h"
#include "service/latest_slot.h"
#include "service/wire/position_codec.h"

namespace headcast {
class FaceModel;
}

namespace headcast::service {

enum class SessionState { kLive = 1, kFinished = 2, kDiscarded = 3 };  // = proto's values

struct PoseSample {
  bool found = false;
  double yaw_deg = 0, pitch_deg = 0, roll_deg = 0;
  std::array<double, 3> translation_cm{};
  int64_t timestamp_us = 0;
  uint64_t sequence = 0;
  std::string session_id;
  std::vector<float> expression_weights;  // 53 (Topology.morph_target_names order) or none
  // Only on the poses given to pose watchers (never stored in session views): the frame
  // (shared pixels), its 68 landmarks as x, y pairs, and when its tracking began.
  cv::Mat image;
  std::vector<float> landmarks_px;
  int64_t tracked_unix_us = 0;
};

struct SlotInfo {
  bool filled = false;
  double score = 0, yaw_deg = 0;
  cv::Mat thumbnail;  // the slot's frame, 160 px wide (the kiosk page's slot pictures)
};

// A version as it goes on the wire: encoded once for every encoding, shared by everyone.
class PublishedVersion {
 public:
  PublishedVersion(AvatarVersion avatar, const std::vector<float>& positions_m, const std::vector<float>& base_m,
                   int64_t ready_unix_us);
  const AvatarVersion& avatar() const { return avatar_; }
  int64_t ready_unix_us() const { return ready_unix_us_; }
  const wire::EncodedPositions& encoded(wire::Encoding e) const { return encoded_[static_cast<int>(e) - 1]; }
  // The GLB, encoded on first use (GetAvatar, --out-dir) and then kept.
  std::shared_ptr<const std::vector<uint8_t>> glb(const FaceModel& model) const;
  // Forgets the cached GLB once it is on disk: GetAvatar then streams the file, and the
  // 64 session records kept do not each hold a few MB (glb() re-encodes if needed).
  void release_glb() const;

 private:
  AvatarVersion avatar_;
  int64_t ready_unix_us_;
  std::array<wire::EncodedPositions, 3> encoded_;
  mutable std::mutex glb_mutex_;
  mutable std::shared_ptr<const std::vector<uint8_t>> glb_;
};

// An immutable picture of one session; a new one replaces it on every change.
struct SessionView {
  std::string id;
  SessionState state = SessionState::kLive;
  std::shared_ptr<const PublishedVersion> version;  // null before the first mesh
  std::array<SlotInfo, kNumSlots> slots{};
  PoseSample pose;
  std::string message;  // what the session waits for, for operators and progress displays
  int64_t started_unix_ms = 0, ended_unix_ms = 0;
  std::string glb_path;  // the final avatar in --out-dir, once written
  std::vector<uint64_t>
      slot_frame_sequences;  // source frame numbers that entered the slots (last 64)
};
using SessionPtr = std::shared_ptr<const SessionView>;

class AvatarHub {
 public:
  using Subscriber = std::shared_ptr<LatestSlot<SessionPtr>>;
  using PoseWatcher = std::shared_ptr<LatestSlot<PoseSample>>;

  AvatarHub(DaemonStats& stats, size_t keep_finished = 32) : stats_(stats), keep_finished_(keep_finished) {}

  // The one record of every session (the live one and the last keep_finished finished
  // ones): `change` is applied to a copy of session `id`'s record, which then replaces it
  // and goes to every subscriber slot. An id the hub does not know is made a new record
  // when `create` (a session that starts), else nothing changes and the result is null (a
  // late change to a session that has fallen out of the records). `change` runs under the
  // hub's lock: it only sets fields.
  SessionPtr update(const std::string& id, const std::function<void(SessionView&)>& change,
                    bool create = false);
  void publish_pose(const PoseSample& pose);

  // A new subscriber's slot starts with the live session's view, if there is one.
  Subscriber subscribe();
  void unsubscribe(const Subscriber& s);
  PoseWatcher watch_pose();
  void unwatch_pose(const PoseWatcher& w);

  SessionPtr find(const std::string& id) const;  // null if unknown
  SessionPtr latest() const;                     // the live session, else the newest one
  std::vector<SessionPtr> sessions() const;      // oldest first

  // Closes every slot: streaming handlers see it and return (SIGTERM).
  void shutdown();

 private:
  void store_and_send_locked(SessionPtr view);

  DaemonStats& stats_;
  size_t keep_finished_;
  mutable std::mutex mutex_;
  std::deque<SessionPtr> sessions_;  // oldest first; the live one, if any, is last
  std::list<Subscriber> subscribers_;
  std::list<PoseWatcher> pose_watchers_;
  bool shut_down_ = false;
};

}  // namespace headcast::service
