#include "service/pipeline.h"

#include <ctime>
#include <filesystem>

#include "core/common/binary_io.h"
#include "core/common/error.h"
#include "core/model/face_model.h"
#include "core/shape/shape_reconstructor.h"
#include "service/log.h"

namespace headcast::service {
namespace {

using Clock = std::chrono::steady_clock;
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
  if (!slots.best[0]) return "look straight at the camera";
  if (!slots.best[1]) return "turn your head slowly to your right";
  if (!slots.best[2]) return "turn your head slowly to your left";
  return "all views captured; refining";
}

}  // namespace

Pipeline::Pipeline(const FaceModel& model, const ShapeMethods& shape, const AvatarTopology& topology,
                   std::unique_ptr<LandmarkDetector> detector, std::unique_ptr<capture::FrameSource> source,
                   AvatarHub& hub, DaemonStats& stats, PipelineConfig config)
    : model_(model),
      shape_(shape),
      topology_(topology),
      tracker_(std::move(detector), LandmarkModelPoints::from_model(model), config.tracking),
      source_(std::move(source)),
      hub_(hub),
      stats_(stats),
      config_(std::move(config)),
      selector_(config_.selection) {}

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
  while (running_) {
    capture::Frame f;
    // A phone pushing frames is the camera while it pushes (PushFrames).
    const bool got = push_.active() ? push_.read(f, kPoll) : source_->read(f, kPoll);
    if (!got) {
      if (source_->finished() && !reported_end) {
        HC_LOG_INFO("source finished: %s", source_->describe().c_str());
        reported_end = true;
      }
      const std::string e = source_->last_error();
      if (e != last_error && !e.empty()) HC_LOG_WARN("camera: %s", e.c_str());
      last_error = e;
      continue;
    }
    ++stats_.frames_captured;
    f.bgr = f.bgr.clone();  // sources may reuse their buffers for the next frame
    if (frames_.put(std::move(f))) ++stats_.frames_dropped;  // the tracker was busy
  }
}

void Pipeline::tracking_loop() {
  while (running_) {
    std::optional<capture::Frame> f = frames_.take(kPoll);
    const auto now = Clock::now();
    if (!f) {
      std::lock_guard<std::mutex> lock(session_mutex_);
      if (!live_id_.empty() && now - last_face_seen_ > std::chrono::duration<double>(config_.gone_timeout_s))
        end_session_locked(false);
      continue;
    }
    TrackedFace face;
    try {
      face = tracker_.track(f->bgr, f->timestamp_us, f->sequence);
    } catch (const Error& e) {
      HC_LOG_WARN("tracking: %s", e.what());
      continue;
    }
    ++stats_.frames_tracked;
    PoseSample pose;
    {
      std::lock_guard<std::mutex> lock(session_mutex_);
      handle_frame_locked(*f, face, now);
      pose = last_pose_;
    }
    hub_.publish_pose(pose);
  }
}

void Pipeline::handle_frame_locked(const capture::Frame& frame, const TrackedFace& face, Clock::time_point now) {
  if (face.found) {
    last_face_seen_ = now;
    if (live_id_.empty()) start_session_locked();  // resets the selector for the new person
  }
  // Every frame, found or not: the selector's stability factor needs consecutive frames.
  const std::vector<SelectedFrame> improved = selector_.offer(frame.bgr, face);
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
  for (const SelectedFrame& s : improved) {
    const int i = static_cast<int>(s.slot);  // Slot and AvatarSlot share their order
    slots_.best[i] = AvatarView{s.image, s.landmarks, s.pose, s.score, s.timestamp_us, s.sequence};
    ++slots_.revision[i];
    if (s.slot == Slot::kFrontal && slots_.revision[i] == 1) first_frontal_ = now;
    HC_LOG_DEBUG("session %s: better %s view (yaw %.1f, score %.3f)", live_id_.c_str(), slot_name(s.slot),
                 s.pose.yaw_deg, s.score);
  }
  const AvatarSlots& slots = slots_;
  if (jobs_.put({live_id_, slots, false, false, first_frontal_})) ++stats_.jobs_superseded;
  const PoseSample pose = last_pose_;
  update_view(live_id_, [&](SessionView& v) {
    for (int s = 0; s < kNumAvatarSlots; ++s)
      if (slots.best[s]) v.slots[s] = {true, slots.best[s]->score, slots.best[s]->pose.yaw_deg};
    v.pose = pose;
    v.message = guidance(slots);
  });
}

void Pipeline::start_session_locked() {
  live_id_ = make_session_id(++session_counter_);
  slots_ = {};
  selector_.reset();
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
    if (job->discard) {
      update_view(job->session_id, [&](SessionView& v) {
        v.state = SessionState::kDiscarded;
        v.ended_unix_ms = unix_ms();
        v.message = "reset by the operator";
      });
      ++stats_.sessions_finished;
      if (session == job->session_id) avatar.reset();
      continue;
    }
    if (session != job->session_id || !avatar) {
      session = job->session_id;
      avatar = std::make_unique<IncrementalAvatar>(shape_, config_.texture, config_.method);
    }
    try {
      // A new shape first, then its texture (IncrementalAvatar makes them as two
      // versions), unless a newer job is already waiting: it supersedes this texture.
      uint64_t published_mesh = avatar->latest() ? avatar->latest()->mesh_version : 0;
      for (std::optional<AvatarVersion> v = avatar->update(job->slots); v;
           v = (job->finish || jobs_.empty()) ? avatar->update(job->slots) : std::nullopt) {
        ++stats_.reconstructions;
        const bool new_mesh = v->mesh_version != published_mesh;
        published_mesh = v->mesh_version;
        const uint64_t mesh_version = v->mesh_version, texture_version = v->texture_version;
        const double ms = 1e3 * (v->seconds_shape + v->seconds_texture);
        const std::vector<float> positions = topology_.positions_m(*v->vertices_cm);
        auto pub = std::make_shared<const PublishedVersion>(std::move(*v), positions, topology_.base_positions_m,
                                                            unix_us());
        if (new_mesh && mesh_version == 1) {
          stats_.first_mesh_latency_ms =
              std::chrono::duration<double, std::milli>(Clock::now() - job->first_frontal).count();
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
      HC_LOG_WARN("session %s: reconstruction failed, keeping the previous version: %s", session.c_str(), e.what());
    }
    if (!job->finish) continue;

    // The session is over: its latest version is final.
    std::string path;
    SessionPtr current;
    {
      std::lock_guard<std::mutex> lock(views_mutex_);
      current = std::make_shared<const SessionView>(views_[session]);
    }
    if (current->version && !config_.out_dir.empty()) {
      try {
        const auto glb = current->version->glb(model_);
        std::filesystem::create_directories(config_.out_dir);
        path = (std::filesystem::path(config_.out_dir) / (session + ".glb")).string();
        write_file_atomic(path, glb->data(), glb->size());
        HC_LOG_INFO("session %s: wrote %s (%zu bytes, mesh version %llu)", session.c_str(), path.c_str(), glb->size(),
                    static_cast<unsigned long long>(current->version->avatar().mesh_version));
      } catch (const std::exception& e) {
        HC_LOG_ERROR("session %s: cannot write its avatar: %s", session.c_str(), e.what());
        path.clear();
      }
    }
    update_view(session, [&](SessionView& v) {
      v.state = SessionState::kFinished;
      v.ended_unix_ms = unix_ms();
      v.glb_path = path;
      v.message = v.version ? "finished" : "finished without a frontal view: no avatar";
    });
    ++stats_.sessions_finished;
    avatar.reset();
  }
}

}  // namespace headcast::service
