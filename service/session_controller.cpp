#include "service/session_controller.h"

#include <cstdio>
#include <ctime>

#include <opencv2/imgproc.hpp>

#include "service/guidance.h"
#include "service/log.h"
#include "service/unix_time.h"

namespace headcast::service {
namespace {

constexpr size_t kKeepSlotSequences = 64;  // SessionView::slot_frame_sequences

// "20261213-023850-1": sortable, readable in logs and file names, unique per daemon run.
std::string make_session_id(uint64_t counter) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
  return std::string(stamp) + "-" + std::to_string(counter);
}

// What a person in front of the kiosk should do next.
std::string guidance(const AvatarSlots& slots) {
  return guidance_for({bool(slots.best[0]), bool(slots.best[1]), bool(slots.best[2])}, false).text;
}

// The kiosk page's slot picture (service/http/): small, so that the session records kept
// hold kilobytes, not full frames.
cv::Mat slot_thumbnail(const cv::Mat& image) {
  if (image.empty()) return {};
  cv::Mat small;
  const double s = 160.0 / image.cols;
  cv::resize(image, small, cv::Size(), s, s, cv::INTER_AREA);
  return small;
}

}  // namespace

SessionController::SessionController(const FaceModel& model, SessionRules rules, double focal_px,
                                     AvatarHub& hub, ReconstructionWorker& worker,
                                     LiveExpression& expression, DaemonStats& stats)
    : rules_(std::move(rules)),
      hub_(hub),
      worker_(worker),
      expression_(expression),
      stats_(stats),
      selector_(rules_.selection) {
  if (rules_.identity_fitter)
    identity_ = std::make_unique<IdentityGuard>(model, *rules_.identity_fitter, focal_px);
}

SessionController::~SessionController() = default;

PoseSample SessionController::on_frame(const capture::Frame& frame, const TrackedFace& face,
                                       std::vector<float> weights, Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  handle_frame_locked(frame, face, now);
  if (last_pose_.found) last_pose_.expression_weights = std::move(weights);
  return last_pose_;
}

bool SessionController::face_gone_locked(Clock::time_point now) const {
  return !live_id_.empty() &&
         now - last_face_seen_ > std::chrono::duration<double>(rules_.gone_timeout_s);
}

void SessionController::on_no_frame(Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (face_gone_locked(now)) end_session_locked(false);
}

void SessionController::handle_frame_locked(const capture::Frame& frame, const TrackedFace& face,
                                            Clock::time_point now) {
  bool admitted = true;  // false: a track not yet shown to be this session's person
  if (face.found) {
    last_face_seen_ = now;
    if (live_id_.empty()) {
      start_session_locked();  // resets the selector for the new person
      session_track_id_ = face.track_id;
    } else if (identity_) {
      admitted = check_identity_locked(frame, face);
    }
  }
  // Every frame, found or not: the selector's stability factor needs consecutive frames.
  // A frame of an unverified track counts as no face for it.
  const std::vector<SelectedFrame> improved =
      selector_.offer(frame.bgr, admitted ? face : TrackedFace{});
  last_pose_ = PoseSample{};
  last_pose_.found = face.found;
  last_pose_.timestamp_us = frame.timestamp_us;
  last_pose_.sequence = frame.sequence;
  last_pose_.session_id = live_id_;
  if (!face.found) {
    if (face_gone_locked(now)) end_session_locked(false);
    return;
  }
  // The smoothed pose: it drives a live avatar, where the raw pose's jitter would show.
  last_pose_.yaw_deg = face.smoothed_pose.yaw_deg;
  last_pose_.pitch_deg = face.smoothed_pose.pitch_deg;
  last_pose_.roll_deg = face.smoothed_pose.roll_deg;
  for (int a = 0; a < 3; ++a) last_pose_.translation_cm[a] = face.smoothed_pose.translation_cm[a];

  HC_LOG_DEBUG("frame %llu: face %.0f px, yaw %.1f pitch %.1f roll %.1f, fit %.2f",
               static_cast<unsigned long long>(frame.sequence), face.landmarks.box.width,
               face.pose.yaw_deg, face.pose.pitch_deg, face.pose.roll_deg, face.fit_quality);
  if (improved.empty()) return;
  std::vector<uint64_t> entered;  // their frame numbers
  std::vector<int> changed_slots;
  for (const SelectedFrame& s : improved) {
    // Every slot candidate is checked against the session's frontal frame: a frame of
    // another person never enters the avatar.
    if (identity_ && !admit_slot_frame_locked(s)) continue;
    const int i = static_cast<int>(s.slot);  // AvatarSlots is indexed by Slot
    slots_.best[i] = s;
    ++slots_.revision[i];
    entered.push_back(s.sequence);
    changed_slots.push_back(i);
    if (s.slot == Slot::kFrontal && slots_.revision[i] == 1) first_frontal_ = now;
    HC_LOG_DEBUG(
        "session %s: better %s view (frame %llu at %.2f s, yaw %.1f, score %.3f: sharpness %.2f, "
        "eyes %.2f, mouth %.2f, stability %.2f)",
        live_id_.c_str(), slot_name(s.slot), static_cast<unsigned long long>(s.sequence),
        s.timestamp_us / 1e6, s.pose.yaw_deg, s.score, s.factors.sharpness, s.factors.eyes,
        s.factors.mouth, s.factors.stability);
  }
  if (identity_ && identity_mismatches_ >= rules_.identity_mismatches) {
    person_changed_locked("slot frames of another person", face.track_id);
    return;
  }
  if (entered.empty()) return;
  if (worker_.submit({live_id_, slots_, false, false, first_frontal_})) ++stats_.jobs_superseded;
  publish_slots_locked(entered, changed_slots);
}

void SessionController::publish_slots_locked(const std::vector<uint64_t>& entered,
                                             const std::vector<int>& changed_slots) {
  // Only the slots that changed get a new picture (made here, not under the hub's lock);
  // the others keep the one their record has.
  std::array<cv::Mat, kNumSlots> thumbnails;
  for (const int s : changed_slots) thumbnails[s] = slot_thumbnail(slots_.best[s]->image);
  const std::string message = guidance(slots_);
  hub_.update(live_id_, [&](SessionView& v) {
    for (const int s : changed_slots) {
      v.slots[s].filled = true;
      v.slots[s].score = slots_.best[s]->score;
      v.slots[s].yaw_deg = slots_.best[s]->pose.yaw_deg;
      v.slots[s].thumbnail = thumbnails[s];
    }
    v.pose = last_pose_;
    v.message = message;
    for (const uint64_t seq : entered) v.slot_frame_sequences.push_back(seq);
    if (v.slot_frame_sequences.size() > kKeepSlotSequences)
      v.slot_frame_sequences.erase(v.slot_frame_sequences.begin(),
                                   v.slot_frame_sequences.end() - kKeepSlotSequences);
  });
}

bool SessionController::check_identity_locked(const capture::Frame& frame,
                                              const TrackedFace& face) {
  if (face.track_id != session_track_id_ && !track_unverified_) {
    // The tracker lost the face and found one: another person until shown otherwise.
    track_unverified_ = true;
    identity_mismatches_ = 0;
    HC_LOG_DEBUG("session %s: the tracker found a face anew (track %llu): checking who it is",
                 live_id_.c_str(), static_cast<unsigned long long>(face.track_id));
  }
  if (!identity_->has_reference()) {
    // No frontal frame yet: nothing can show that a new track is the same person.
    if (track_unverified_)
      person_changed_locked("the tracker found another face before a frontal view", face.track_id);
    return true;
  }
  if (!track_unverified_ && ++frames_since_identity_check_ < rules_.identity_check_interval)
    return true;
  frames_since_identity_check_ = 0;
  const std::optional<ViewConsistency> c = identity_->compare(frame.bgr, face.landmarks.points);
  if (!c) return !track_unverified_;  // no verdict (too few common points): nothing changes
  if (c->same_person) {
    identity_mismatches_ = 0;
    if (track_unverified_) {
      track_unverified_ = false;
      session_track_id_ = face.track_id;
      HC_LOG_DEBUG("session %s: the new track is the same person (score %.2f)", live_id_.c_str(),
                   c->score);
    }
    return true;
  }
  ++identity_mismatches_;
  if (track_unverified_ || identity_mismatches_ >= rules_.identity_mismatches) {
    char why[160];
    std::snprintf(why, sizeof why,
                  "another person (mismatch score %.2f, skin colour distance %.1f)", c->score,
                  c->chroma_distance);
    person_changed_locked(why, face.track_id);
    return true;  // the frame is the new session's first
  }
  return false;  // a first mismatch: this frame stays out of the slots
}

bool SessionController::admit_slot_frame_locked(const SelectedFrame& s) {
  if (!identity_->has_reference()) {
    if (s.slot == Slot::kFrontal) identity_->set_reference(s.image, s.landmarks.points);
    return true;
  }
  const std::optional<ViewConsistency> c = identity_->compare(s.image, s.landmarks.points);
  if (!c || c->same_person) return true;  // no verdict cannot accuse anyone
  ++stats_.slot_frames_other_person;
  ++identity_mismatches_;
  HC_LOG_INFO(
      "session %s: %s candidate (frame %llu) shows another person (mismatch score %.2f): left out",
      live_id_.c_str(), slot_name(s.slot), static_cast<unsigned long long>(s.sequence), c->score);
  return false;
}

void SessionController::person_changed_locked(const std::string& why, uint64_t track_id) {
  ++stats_.person_changes;
  HC_LOG_INFO("session %s: the person changed (%s)", live_id_.c_str(), why.c_str());
  end_session_locked(false);
  start_session_locked();
  session_track_id_ = track_id;
}

void SessionController::start_session_locked() {
  live_id_ = make_session_id(++session_counter_);
  slots_ = {};
  selector_.reset();
  if (identity_) identity_->reset();
  expression_.set_identity(nullptr);  // the neutral head until this person's first mesh
  track_unverified_ = false;
  identity_mismatches_ = frames_since_identity_check_ = 0;
  ++stats_.sessions_started;
  HC_LOG_INFO("session %s started: a face appeared", live_id_.c_str());
  const std::string message = guidance(slots_);
  hub_.update(
      live_id_,
      [&](SessionView& v) {
        v.state = SessionState::kLive;
        v.started_unix_ms = unix_ms();
        v.message = message;
      },
      true);
}

SessionPtr SessionController::end_session_locked(bool discard) {
  const std::string id = live_id_;
  live_id_.clear();
  HC_LOG_INFO("session %s %s", id.c_str(), discard ? "reset" : "ended: finishing its avatar");
  // The worker publishes the final state once the last version is made (and written).
  worker_.submit({id, slots_, !discard, discard, first_frontal_});
  slots_ = {};
  selector_.reset();
  return hub_.find(id);
}

SessionPtr SessionController::reset_live() {
  std::lock_guard<std::mutex> lock(mutex_);
  return live_id_.empty() ? nullptr : end_session_locked(true);
}

SessionPtr SessionController::finalise_live() {
  std::lock_guard<std::mutex> lock(mutex_);
  return live_id_.empty() ? nullptr : end_session_locked(false);
}

void SessionController::new_shape(const std::string& session,
                                  std::shared_ptr<const std::vector<float>> vertices_cm,
                                  std::optional<LiveExpression::NeutralFrame> neutral) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (session == live_id_) expression_.set_identity(std::move(vertices_cm), std::move(neutral));
}

}  // namespace headcast::service
