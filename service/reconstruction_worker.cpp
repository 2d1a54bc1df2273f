#include "service/reconstruction_worker.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "core/common/error.h"
#include "service/log.h"
#include "service/unix_time.h"

namespace headcast::service {
namespace {

constexpr std::chrono::milliseconds kPoll{100};  // how often an idle worker looks at running_

}  // namespace

ReconstructionWorker::ReconstructionWorker(const ShapeMethods& shape,
                                           const AvatarTopology& topology, AvatarHub& hub,
                                           SessionArchive& archive, DaemonStats& stats,
                                           ReconstructionConfig config, NewShape new_shape)
    : shape_(shape),
      topology_(topology),
      hub_(hub),
      archive_(archive),
      stats_(stats),
      config_(std::move(config)),
      new_shape_(std::move(new_shape)),
      boundary_(stats.exceptions_caught) {}

ReconstructionWorker::~ReconstructionWorker() { stop(); }

void ReconstructionWorker::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { loop(); });
}

void ReconstructionWorker::stop() {
  running_ = false;  // the loop drains the board first
  if (thread_.joinable()) thread_.join();
}

// Linux gives each thread its own nice value: setpriority on the thread id changes only
// this thread (POSIX would have it change the process). Nicer is always allowed.
void ReconstructionWorker::lower_priority() {
  if (config_.nice <= 0) return;
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  errno = 0;
  const int base = ::getpriority(PRIO_PROCESS, tid);
  const int target = std::min(19, (errno == 0 ? base : 0) + config_.nice);
  if (::setpriority(PRIO_PROCESS, tid, target) != 0)
    HC_LOG_WARN("reconstruction thread: cannot set nice %d (%s); it competes with the camera path",
                target, std::strerror(errno));
}

void ReconstructionWorker::loop() {
  lower_priority();
  while (running_ || !jobs_.empty()) {
    std::optional<ReconstructionJob> job = jobs_.take(kPoll);
    if (!job) continue;
    // An exception costs this job (the previous version stays); a finishing session is
    // still finished, so it never stays live forever.
    if (!boundary_.run("reconstruction", [&] { run_job(*job); }) && job->finish) {
      boundary_.run("reconstruction", [&] { archive_.finish(job->session_id); });
      avatar_.reset();
    }
  }
}

void ReconstructionWorker::run_job(ReconstructionJob& job) {
  if (job.discard) {
    // The record was marked discarded by the reset itself (Pipeline::reset_live): the
    // worker only drops what it kept for the session.
    if (session_ == job.session_id) avatar_.reset();
    return;
  }
  if (session_ != job.session_id || !avatar_) {
    session_ = job.session_id;
    avatar_ = std::make_unique<IncrementalAvatar>(shape_, config_.texture, config_.method);
  }
  try {
    uint64_t published_mesh = avatar_->latest() ? avatar_->latest()->mesh_version : 0;
    // IncrementalAvatar makes a new shape and then its texture as two versions.
    for (std::optional<AvatarVersion> v = avatar_->update(job.slots); v;) {
      const bool new_mesh = v->mesh_version != published_mesh;
      published_mesh = v->mesh_version;
      publish(job, std::move(*v), new_mesh);
      const bool newer_job_waits = !jobs_.empty();
      if (newer_job_waits && !job.finish) break;  // its shape supersedes this one's texture
      v = avatar_->update(job.slots);
    }
  } catch (const Error& e) {
    HC_LOG_WARN("session %s: reconstruction failed, keeping the previous version: %s",
                session_.c_str(), e.what());
  }
  if (!job.finish) return;
  archive_.finish(session_);
  avatar_.reset();
}

void ReconstructionWorker::publish(const ReconstructionJob& job, AvatarVersion v, bool new_mesh) {
  ++stats_.reconstructions;
  const uint64_t mesh_version = v.mesh_version, texture_version = v.texture_version;
  const double ms = 1e3 * (v.seconds_shape + v.seconds_texture);
  const std::string& session = job.session_id;
  if (new_mesh && new_shape_) {
    // Live expression solves against this person's shape from now on, measured from the
    // frontal frame the shape was made from.
    std::optional<LiveExpression::NeutralFrame> neutral;
    if (const auto& f = job.slots.best[static_cast<int>(Slot::kFrontal)])
      neutral = LiveExpression::NeutralFrame{f->landmarks, f->pose, f->image.size()};
    new_shape_(session, v.vertices_cm, std::move(neutral));
  }
  const std::vector<float> positions = topology_.positions_m(*v.vertices_cm);
  auto pub = std::make_shared<const PublishedVersion>(std::move(v), positions,
                                                      topology_.base_positions_m, unix_us());
  if (new_mesh && mesh_version == 1) {
    stats_.first_mesh_latency_ms = std::chrono::duration<double, std::milli>(
                                       std::chrono::steady_clock::now() - job.first_frontal)
                                       .count();
    HC_LOG_INFO("session %s: first mesh %.0f ms after the first frontal frame (shape %.1f ms)",
                session.c_str(), stats_.first_mesh_latency_ms.load(), ms);
  } else if (new_mesh) {
    HC_LOG_INFO("session %s: mesh version %llu (shape %.1f ms)", session.c_str(),
                static_cast<unsigned long long>(mesh_version), ms);
  } else {
    HC_LOG_INFO("session %s: texture version %llu (%.0f ms)", session.c_str(),
                static_cast<unsigned long long>(texture_version), ms);
  }
  hub_.update(session, [&](SessionView& view) { view.version = pub; });
}

}  // namespace headcast::service
