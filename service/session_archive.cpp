#include "service/session_archive.h"

#include "core/model/face_model.h"
#include "service/log.h"
#include "service/unix_time.h"

namespace headcast::service {

SessionArchive::SessionArchive(const FaceModel& model, AvatarHub& hub, AvatarStoreConfig store,
                               DaemonStats& stats)
    : model_(model), hub_(hub), stats_(stats), store_(std::move(store), stats) {}

// The operator's reset marks the record at once (Pipeline::reset_live), before the worker
// reaches the reset. A second call for the same session changes nothing and is not counted.
SessionPtr SessionArchive::discard(const std::string& session) {
  bool changed = false;
  SessionPtr view = hub_.update(session, [&](SessionView& v) {
    if (v.state == SessionState::kDiscarded) return;
    changed = true;
    v.state = SessionState::kDiscarded;
    v.ended_unix_ms = unix_ms();
    v.message = "reset by the operator";
  });
  if (changed) ++stats_.sessions_finished;
  return view;
}

// A failed write is retried by the store in the background; the session is finished either way.
void SessionArchive::finish(const std::string& session) {
  const SessionPtr current = hub_.find(session);
  std::string path;
  if (current && current->version && store_.enabled()) {
    const auto version = current->version;
    const auto glb = version->glb(model_);
    path = store_.save(session, glb,
                       [this, version](const std::string& id, const std::string& written) {
                         hub_.update(id, [&](SessionView& v) {
                           v.glb_path = written;
                           v.message = "finished";
                         });
                         version->release_glb();
                       });
    if (!path.empty()) {
      version->release_glb();
      HC_LOG_INFO("session %s: wrote %s (%zu bytes, mesh version %llu)", session.c_str(),
                  path.c_str(), glb->size(),
                  static_cast<unsigned long long>(version->avatar().mesh_version));
    }
  }
  const bool disk = store_.enabled();
  hub_.update(session, [&](SessionView& v) {
    v.state = SessionState::kFinished;
    v.ended_unix_ms = unix_ms();
    if (!path.empty()) v.glb_path = path;  // a retry may have written it already
    v.message = v.version
                    ? (v.glb_path.empty() && disk ? "finished; its file is not written yet (disk?)"
                                                  : "finished")
                    : "finished without a frontal view: no avatar";
  });
  ++stats_.sessions_finished;
}

}  // namespace headcast::service
