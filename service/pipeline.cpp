#include "service/pipeline.h"

#include "core/common/error.h"
#include "core/expression/live_expression.h"
#include "core/landmarks/mesh_ict_correspondence.h"
#include "core/model/face_model.h"
#include "service/log.h"
#include "service/unix_time.h"

namespace headcast::service {
namespace {

constexpr std::chrono::milliseconds kPoll{100};  // how often idle threads look at running_

// The dense points' places on the ICT surface, for the mesh landmarker's 468 points; the
// 68 alone without it (dlib gives no dense points anyway).
std::unique_ptr<LiveExpression> make_live_expression(const FaceModel& model, double focal_px) {
  std::unique_ptr<MeshIctCorrespondence> mesh;
  try {
    mesh = std::make_unique<MeshIctCorrespondence>(MeshIctCorrespondence::load());
  } catch (const Error& e) {
    HC_LOG_WARN("live expression from the 68 landmarks only: %s", e.what());
  }
  return std::make_unique<LiveExpression>(model, focal_px, mesh.get());
}

}  // namespace

Pipeline::Pipeline(const FaceModel& model, const ShapeMethods& shape, const AvatarTopology& topology,
                   std::unique_ptr<LandmarkDetector> detector, std::unique_ptr<capture::FrameSource> source,
                   AvatarHub& hub, DaemonStats& stats, PipelineConfig config)
    : tracker_(std::move(detector), LandmarkModelPoints::from_model(model), config.tracking),
      expression_(make_live_expression(model, config.tracking.focal_px)),
      source_(std::move(source)),
      hub_(hub),
      stats_(stats),
      on_camera_state_(std::move(config.on_camera_state)),
      camera_gone_after_(config.camera_gone_after),
      archive_(model, hub, std::move(config.store), stats),
      worker_(shape, topology, hub, archive_, stats, std::move(config.reconstruction),
              [this](const std::string& session, std::shared_ptr<const std::vector<float>> vertices,
                     std::optional<LiveExpression::NeutralFrame> neutral) {
                sessions_.new_shape(session, std::move(vertices), std::move(neutral));
              }),
      sessions_(model, std::move(config.sessions), config.tracking.focal_px, hub, worker_, *expression_, stats),
      boundary_(stats.exceptions_caught) {}

Pipeline::~Pipeline() { stop(); }

void Pipeline::start() {
  if (running_.exchange(true)) return;
  worker_.start();
  tracking_thread_ = std::thread([this] { tracking_loop(); });
  capture_thread_ = std::thread([this] { capture_loop(); });
}

void Pipeline::stop() {
  if (!running_.exchange(false)) return;
  push_.close();
  if (capture_thread_.joinable()) capture_thread_.join();
  if (tracking_thread_.joinable()) tracking_thread_.join();
  sessions_.finalise_live();
  worker_.stop();    // drains the board: the live session's last version is made and written
  archive_.stop();   // writes that failed get one last try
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
  const bool ok = got || now - last_frame_at_ < camera_gone_after_;
  if (ok == camera_ok_ && camera_state_reported_) return;
  if (!ok && camera_state_reported_) {
    ++stats_.camera_losses;
    HC_LOG_WARN("camera gone: no frame for %lld ms (%s); health: NOT_SERVING",
                static_cast<long long>(camera_gone_after_.count()),
                source_->describe().c_str());
  } else if (ok && camera_state_reported_) {
    HC_LOG_INFO("camera back: frames arrive again; health: SERVING");
  }
  camera_ok_ = ok;
  camera_state_reported_ = true;
  stats_.camera_ok = ok;
  if (on_camera_state_) on_camera_state_(ok);
}

void Pipeline::tracking_loop() {
  while (running_) {
    std::optional<capture::Frame> f = frames_.take(kPoll);
    const auto now = Clock::now();
    if (!f) {
      boundary_.run("tracking", [&] { sessions_.on_no_frame(now); });
      continue;
    }
    // A cv::Exception or bad_alloc from OpenCV, dlib or Eigen on a strange frame drops
    // that frame; the next one is tracked as usual.
    boundary_.run("tracking", [&] { track_frame(*f, now); });
  }
}

void Pipeline::track_frame(const capture::Frame& f, Clock::time_point now) {
  const int64_t tracked_unix_us = unix_us();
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
  PoseSample pose = sessions_.on_frame(f, face, std::move(weights), now);
  // For the browser kiosk (service/http/): the frame (shared, not copied: capture cloned
  // it) and its landmarks travel with the published pose only, never into session views.
  pose.image = f.bgr;
  pose.tracked_unix_us = tracked_unix_us;
  if (face.found)
    for (const cv::Point2f& p : face.landmarks.points) pose.landmarks_px.insert(pose.landmarks_px.end(), {p.x, p.y});
  hub_.publish_pose(pose);
}

}  // namespace headcast::service
