#include "service/pipeline.h"

#include <opencv2/imgproc.hpp>

#include "core/expression/live_expression.h"
#include "core/landmarks/mesh_ict_correspondence.h"
#include "service/guidance.h"

#include <cstdio>
#include <ctime>

#include "core/common/error.h"
#include "core/model/face_model.h"
#include "core/shape/shape_reconstructor.h"
#include "service/log.h"

namespace headcast::service {
namespace {

constexpr std::chrono::milliseconds kPoll{100};  // how often idle threads look at running_
constexpr size_t kKeepViews = 64;                // session records kept for ListSessions/GetAvatar

int64_t unix_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}
int64_t unix_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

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

// The kiosk page's slot picture (service/http/): small, so that the 33 session views kept
// hold kilobytes, not full frames.
cv::Mat slot_thumbnail(const cv::Mat& image) {
  if (image.empty()) return {};
  cv::Mat small;
  const double s = 160.0 / image.cols;
  cv::resize(image, small, cv::Size(), s, s, cv::INTER_AREA);
  return small;
}

}  // namespace

Pipeline::Pipeline(const FaceModel& model, const ShapeMethods& shape,
                   const AvatarTopology& topology, std::unique_ptr<LandmarkDetector> detector,
                   std::unique_ptr<capture::FrameSource> source, AvatarHub& hub, DaemonStats& stats,
                   PipelineConfig config)
    : model_(model),
      shape_(shape),
      topology_(topology),
      tracker_(std::move(detector), LandmarkModelPoints::from_model(model), config.tracking),
      source_(std::move(source)),
      hub_(hub),
      stats_(stats),
      config_(std::move(config)),
      store_(AvatarStoreConfig{config_.out_dir, config_.out_max_files, config_.out_max_bytes},
             stats),
      boundary_(stats.exceptions_caught),
      selector_(config_.selection) {
  if (config_.identity_fitter)
    identity_ = std::make_unique<IdentityGuard>(model_, *config_.identity_fitter,
                                                config_.tracking.focal_px);
  // The dense points' places on the ICT surface, for the mesh landmarker's 468 points; the
  // 68 alone without it (dlib gives no dense points anyway).
  std::unique_ptr<MeshIctCorrespondence> mesh;
  try {
    mesh = std::make_unique<MeshIctCorrespondence>(MeshIctCorrespondence::load());
  } catch (const Error& e) {
    HC_LOG_WARN("live expression from the 68 landmarks only: %s", e.what());
  }
  expression_ = std::make_unique<LiveExpression>(model_, config_.tracking.focal_px, mesh.get());
}

Pipeline::~Pipeline() { stop(); }

void Pipeline::start() {
  if (running_.exchange(true)) return;
  worker_running_ = true;
  worker_thread_ = std::thread([this] { worker_loop(); });
  tracking_thread_ = std::thread([this] { tracking_loop(); });
  capture_thread_ = std::thread([this] { capture_loop(); });
}

void Pipeline::stop() {
  if (!running_.exchange(false)) return;
  push_.close();
  if (capture_thread_.joinable()) capture_thread_.join();
  if (tracking_thread_.joinable()) tracking_thread_.join();
  {
    std::lock_guard<std::mutex> lock(session_mutex_);
    if (!live_id_.empty()) end_session_locked(false);
  }
  worker_running_ = false;  // the worker drains the board first
  if (worker_thread_.joinable()) worker_thread_.join();
  store_.stop();  // writes that failed get one last try
}

template <typename F>
SessionPtr Pipeline::update_view(const std::string& id, F&& change) {
  SessionPtr out;
  {
    std::lock_guard<std::mutex> lock(views_mutex_);
    SessionView& v = views_[id];
    v.id = id;
    change(v);
    out = std::make_shared<const SessionView>(v);
    while (views_.size() > kKeepViews) views_.erase(views_.begin());  // ids sort by time
  }
  hub_.publish(out);
  return out;
}

void Pipeline::capture_loop() {
  bool reported_end = false;
  std::string last_error;
  last_frame_at_ = Clock::now();
  while (running_) {
    // Whatever a source throws costs one frame, never the capture thread.
    if (!boundary_.run("capture", [&] { capture_once(reported_end, last_error); }))
      note_frame_arrival(false);
  }
}

void Pipeline::capture_once(bool& reported_end, std::string& last_error) {
  capture::Frame f;
  // A phone pushing frames is the camera while it pushes (PushFrames).
  const bool got = push_.active() ? push_.read(f, kPoll) : source_->read(f, kPoll);
  note_frame_arrival(got);
  if (!got) {
    if (source_->finished() && !reported_end) {
      HC_LOG_INFO("source finished: %s", source_->describe().c_str());
      reported_end = true;
    }
    const std::string e = source_->last_error();
    if (e != last_error && !e.empty()) HC_LOG_WARN("camera: %s", e.c_str());
    last_error = e;
    return;
  }
  ++stats_.frames_captured;
  f.bgr = f.bgr.clone();  // sources may reuse their buffers for the next frame
  if (frames_.put(std::move(f))) ++stats_.frames_dropped;  // the tracker was busy
}

// The camera counts as gone when no frame (camera or phone) came for camera_gone_after;
// the health service then says NOT_SERVING, and SERVING again with the next frame.
void Pipeline::note_frame_arrival(bool got) {
  const auto now = Clock::now();
  if (got) last_frame_at_ = now;
  const bool ok = got || now - last_frame_at_ < config_.camera_gone_after;
  if (ok == camera_ok_ && camera_state_reported_) return;
  if (!ok && camera_state_reported_) {
    ++stats_.camera_losses;
    HC_LOG_WARN("camera gone: no frame for %lld ms (%s); health: NOT_SERVING",
                static_cast<long long>(config_.camera_gone_after.count()),
                source_->describe().c_str());
  } else if (ok && camera_state_reported_) {
    HC_LOG_INFO("camera back: frames arrive again; health: SERVING");
  }
  camera_ok_ = ok;
  camera_state_reported_ = true;
  stats_.camera_ok = ok;
  if (config_.on_camera_state) config_.on_camera_state(ok);
}

void Pipeline::tracking_loop() {
  while (running_) {
    std::optional<capture::Frame> f = frames_.take(kPoll);
    const auto now = Clock::now();
    if (!f) {
      boundary_.run("tracking", [&] {
        std::lock_guard<std::mutex> lock(session_mutex_);
        if (!live_id_.empty() &&
            now - last_face_seen_ > std::chrono::duration<double>(config_.gone_timeout_s))
          end_session_locked(false);
      });
      continue;
    }
    // A cv::Exception or bad_alloc from OpenCV, dlib or Eigen on a strange frame drops
    // that frame; the next one is tracked as usual.
    boundary_.run("tracking", [&] { track_frame(*f, now); });
  }
}

void Pipeline::track_frame(const capture::Frame& f, Clock::time_point now) {
  const int64_t tracked_unix_us = std::chrono::duration_cast<std::chrono::microseconds>(
                                      std::chrono::system_clock::now().time_since_epoch())
                                      .count();
  TrackedFace face;
  try {
    face = tracker_.track(f.bgr, f.timestamp_us, f.sequence);
  } catch (const Error& e) {
    HC_LOG_WARN("tracking: %s", e.what());
    return;
  }
  ++stats_.frames_tracked;
  // Solved here, on the tracking thread: the capture thread never waits for it (it only
  // fills the latest-wins frame slot), and it costs well under a millisecond
  // (bench/expression_bench).
  std::vector<float> weights = expression_->solve(face, f.bgr.size());
  PoseSample pose;
  {
    std::lock_guard<std::mutex> lock(session_mutex_);
    handle_frame_locked(f, face, now);
    if (last_pose_.found) last_pose_.expression_weights = std::move(weights);
    pose = last_pose_;
  }
  // For the browser kiosk (service/http/): the frame (shared, not copied: capture cloned
  // it) and its landmarks travel with the published pose only, never into session views.
  pose.image = f.bgr;
  pose.tracked_unix_us = tracked_unix_us;
  if (face.found)
    for (const cv::Point2f& p : face.landmarks.points)
      pose.landmarks_px.insert(pose.landmarks_px.end(), {p.x, p.y});
  hub_.publish_pose(pose);
}

void Pipeline::handle_frame_locked(const capture::Frame& frame, const TrackedFace& face, Clock::time_point now) {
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
  if (!face.found) {
    last_pose_.session_id = live_id_;
    if (!live_id_.empty() && now - last_face_seen_ > std::chrono::duration<double>(config_.gone_timeout_s))
      end_session_locked(false);
    return;
  }
  last_pose_.session_id = live_id_;
  // The smoothed pose: it drives a live avatar, where the raw pose's jitter would show.
  last_pose_.yaw_deg = face.smoothed_pose.yaw_deg;
  last_pose_.pitch_deg = face.smoothed_pose.pitch_deg;
  last_pose_.roll_deg = face.smoothed_pose.roll_deg;
  for (int a = 0; a < 3; ++a) last_pose_.translation_cm[a] = face.smoothed_pose.translation_cm[a];

  HC_LOG_DEBUG("frame %llu: face %.0f px, yaw %.1f pitch %.1f roll %.1f, fit %.2f",
               static_cast<unsigned long long>(frame.sequence), face.landmarks.box.width, face.pose.yaw_deg,
               face.pose.pitch_deg, face.pose.roll_deg, face.fit_quality);
  if (improved.empty()) return;
  std::vector<uint64_t> entered;
  for (const SelectedFrame& s : improved) {
    // Every slot candidate is checked against the session's frontal frame: a frame of
    // another person never enters the avatar.
    if (identity_ && !admit_slot_frame_locked(s)) continue;
    const int i = static_cast<int>(s.slot);  // AvatarSlots is indexed by Slot
    slots_.best[i] = AvatarView{s.image, s.landmarks, s.pose, s.score, s.timestamp_us, s.sequence};
    ++slots_.revision[i];
    entered.push_back(s.sequence);
    if (s.slot == Slot::kFrontal && slots_.revision[i] == 1) first_frontal_ = now;
    HC_LOG_DEBUG("session %s: better %s view (frame %llu at %.2f s, yaw %.1f, score %.3f: sharpness %.2f, "
                 "eyes %.2f, mouth %.2f, stability %.2f)",
                 live_id_.c_str(), slot_name(s.slot), static_cast<unsigned long long>(s.sequence),
                 s.timestamp_us / 1e6, s.pose.yaw_deg, s.score, s.factors.sharpness, s.factors.eyes,
                 s.factors.mouth, s.factors.stability);
  }
  if (identity_ && identity_mismatches_ >= config_.identity_mismatches) {
    person_changed_locked("slot frames of another person", face.track_id);
    return;
  }
  if (entered.empty()) return;
  const AvatarSlots& slots = slots_;
  if (jobs_.put({live_id_, slots, false, false, first_frontal_})) ++stats_.jobs_superseded;
  const PoseSample pose = last_pose_;
  update_view(live_id_, [&](SessionView& v) {
    for (int s = 0; s < kNumSlots; ++s)
      if (slots.best[s]) {
        v.slots[s].filled = true;
        v.slots[s].score = slots.best[s]->score;
        v.slots[s].yaw_deg = slots.best[s]->pose.yaw_deg;
        v.slots[s].thumbnail = slot_thumbnail(slots.best[s]->image);
      }
    v.pose = pose;
    v.message = guidance(slots);
    for (const uint64_t seq : entered) v.slot_frame_sequences.push_back(seq);
    if (v.slot_frame_sequences.size() > 64)
      v.slot_frame_sequences.erase(v.slot_frame_sequences.begin(),
                                   v.slot_frame_sequences.end() - 64);
  });
}

bool Pipeline::check_identity_locked(const capture::Frame& frame, const TrackedFace& face) {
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
  if (!track_unverified_ && ++frames_since_identity_check_ < config_.identity_check_interval)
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
  if (track_unverified_ || identity_mismatches_ >= config_.identity_mismatches) {
    char why[160];
    std::snprintf(why, sizeof why,
                  "another person (mismatch score %.2f, skin colour distance %.1f)", c->score,
                  c->chroma_distance);
    person_changed_locked(why, face.track_id);
    return true;  // the frame is the new session's first
  }
  return false;  // a first mismatch: this frame stays out of the slots
}

bool Pipeline::admit_slot_frame_locked(const SelectedFrame& s) {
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

void Pipeline::person_changed_locked(const std::string& why, uint64_t track_id) {
  ++stats_.person_changes;
  HC_LOG_INFO("session %s: the person changed (%s)", live_id_.c_str(), why.c_str());
  end_session_locked(false);
  start_session_locked();
  session_track_id_ = track_id;
}

void Pipeline::start_session_locked() {
  live_id_ = make_session_id(++session_counter_);
  slots_ = {};
  selector_.reset();
  if (identity_) identity_->reset();
  expression_->set_identity(nullptr);  // the neutral head until this person's first mesh
  track_unverified_ = false;
  identity_mismatches_ = frames_since_identity_check_ = 0;
  ++stats_.sessions_started;
  HC_LOG_INFO("session %s started: a face appeared", live_id_.c_str());
  update_view(live_id_, [&](SessionView& v) {
    v.state = SessionState::kLive;
    v.started_unix_ms = unix_ms();
    v.message = guidance(slots_);
  });
}

SessionPtr Pipeline::end_session_locked(bool discard) {
  const std::string id = live_id_;
  live_id_.clear();
  HC_LOG_INFO("session %s %s", id.c_str(), discard ? "reset" : "ended: finishing its avatar");
  // The worker publishes the final state once the last version is made (and written).
  jobs_.put({id, slots_, !discard, discard, first_frontal_});
  slots_ = {};
  selector_.reset();
  std::lock_guard<std::mutex> lock(views_mutex_);
  auto it = views_.find(id);
  return it == views_.end() ? nullptr : std::make_shared<const SessionView>(it->second);
}

SessionPtr Pipeline::reset_live() {
  std::lock_guard<std::mutex> lock(session_mutex_);
  return live_id_.empty() ? nullptr : end_session_locked(true);
}

SessionPtr Pipeline::finalise_live() {
  std::lock_guard<std::mutex> lock(session_mutex_);
  return live_id_.empty() ? nullptr : end_session_locked(false);
}

void Pipeline::worker_loop() {
  std::string session;
  std::unique_ptr<IncrementalAvatar> avatar;
  while (worker_running_ || !jobs_.empty()) {
    std::optional<ReconstructionJob> job = jobs_.take(kPoll);
    if (!job) continue;
    // An exception costs this job (the previous version stays); a finishing session is
    // still finished, so it never stays live forever.
    if (!boundary_.run("reconstruction", [&] { run_job(*job, session, avatar); }) && job->finish) {
      boundary_.run("reconstruction", [&] { finish_session_output(job->session_id); });
      avatar.reset();
    }
  }
}

void Pipeline::run_job(ReconstructionJob& job, std::string& session,
                       std::unique_ptr<IncrementalAvatar>& avatar) {
  if (job.discard) {
    update_view(job.session_id, [&](SessionView& v) {
      v.state = SessionState::kDiscarded;
      v.ended_unix_ms = unix_ms();
      v.message = "reset by the operator";
    });
    ++stats_.sessions_finished;
    if (session == job.session_id) avatar.reset();
    return;
  }
  if (session != job.session_id || !avatar) {
    session = job.session_id;
    avatar = std::make_unique<IncrementalAvatar>(shape_, config_.texture, config_.method);
  }
  try {
    // A new shape first, then its texture (IncrementalAvatar makes them as two
    // versions), unless a newer job is already waiting: it supersedes this texture.
    uint64_t published_mesh = avatar->latest() ? avatar->latest()->mesh_version : 0;
    for (std::optional<AvatarVersion> v = avatar->update(job.slots); v;
         v = (job.finish || jobs_.empty()) ? avatar->update(job.slots) : std::nullopt) {
      ++stats_.reconstructions;
      const bool new_mesh = v->mesh_version != published_mesh;
      published_mesh = v->mesh_version;
      const uint64_t mesh_version = v->mesh_version, texture_version = v->texture_version;
      const double ms = 1e3 * (v->seconds_shape + v->seconds_texture);
      const std::vector<float> positions = topology_.positions_m(*v->vertices_cm);
      if (new_mesh) {  // live expression solves against this person's shape from now on,
                       // measured from the frontal frame the shape was made from
        std::optional<LiveExpression::NeutralFrame> neutral;
        if (const auto& f = job.slots.best[static_cast<int>(Slot::kFrontal)])
          neutral = LiveExpression::NeutralFrame{f->landmarks, f->pose, f->image.size()};
        std::lock_guard<std::mutex> lock(session_mutex_);
        if (session == live_id_) expression_->set_identity(v->vertices_cm, std::move(neutral));
      }
      auto pub = std::make_shared<const PublishedVersion>(std::move(*v), positions,
                                                          topology_.base_positions_m, unix_us());
      if (new_mesh && mesh_version == 1) {
        stats_.first_mesh_latency_ms =
            std::chrono::duration<double, std::milli>(Clock::now() - job.first_frontal).count();
        HC_LOG_INFO("session %s: first mesh %.0f ms after the first frontal frame (shape %.1f ms)",
                    session.c_str(), stats_.first_mesh_latency_ms.load(), ms);
      } else if (new_mesh) {
        HC_LOG_INFO("session %s: mesh version %llu (shape %.1f ms)", session.c_str(),
                    static_cast<unsigned long long>(mesh_version), ms);
      } else {
        HC_LOG_INFO("session %s: texture version %llu (%.0f ms)", session.c_str(),
                    static_cast<unsigned long long>(texture_version), ms);
      }
      update_view(session, [&](SessionView& view) { view.version = pub; });
    }
  } catch (const Error& e) {
    HC_LOG_WARN("session %s: reconstruction failed, keeping the previous version: %s",
                session.c_str(), e.what());
  }
  if (!job.finish) return;
  finish_session_output(session);
  avatar.reset();
}

// The session is over: its latest version is final, and goes to --out-dir. A failed write
// is retried by the store in the background; the session is finished either way.
void Pipeline::finish_session_output(const std::string& session) {
  SessionPtr current;
  {
    std::lock_guard<std::mutex> lock(views_mutex_);
    current = std::make_shared<const SessionView>(views_[session]);
  }
  std::string path;
  if (current->version && store_.enabled()) {
    const auto glb = current->version->glb(model_);
    const auto version = current->version;
    path = store_.save(session, glb,
                       [this, version](const std::string& id, const std::string& written) {
                         update_view(id, [&](SessionView& v) {
                           v.glb_path = written;
                           v.message = "finished";
                         });
                         version->release_glb();
                       });
    if (!path.empty()) version->release_glb();
    if (!path.empty())
      HC_LOG_INFO("session %s: wrote %s (%zu bytes, mesh version %llu)", session.c_str(),
                  path.c_str(), glb->size(),
                  static_cast<unsigned long long>(current->version->avatar().mesh_version));
  }
  update_view(session, [&](SessionView& v) {
    v.state = SessionState::kFinished;
    v.ended_unix_ms = unix_ms();
    if (!path.empty()) v.glb_path = path;  // a retry may have written it already
    v.message = v.version ? (v.glb_path.empty() && store_.enabled()
                                 ? "finished; its file is not written yet (disk?)"
                                 : "finished")
                          : "finished without a frontal view: no avatar";
  });
  ++stats_.sessions_finished;
}

}  // namespace headcast::service
