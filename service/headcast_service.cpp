#include "service/headcast_service.h"

#include <opencv2/imgcodecs.hpp>

#include "core/model/face_model.h"
#include "service/log.h"
#include "service/session_messages.h"
#include "service/wire/avatar_messages.h"

namespace headcast::service {
namespace {

constexpr std::chrono::milliseconds kWake{200};  // how often a waiting stream checks for cancellation

int64_t unix_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Equal-time comparison: the time taken does not tell an attacker how much of a guess was right.
bool same_secret(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

grpc::Status shutting_down() { return {grpc::StatusCode::UNAVAILABLE, "headcastd is shutting down"}; }

// Writes one session view to a subscriber: what it has not seen yet, in the order the
// protocol promises (status, topology once per session, mesh, texture).
class SubscriberStream {
 public:
  SubscriberStream(grpc::ServerWriter<v1::AvatarUpdate>* writer, const v1::Topology& topology, wire::Encoding encoding,
                   bool skip_texture, size_t chunk_bytes, DaemonStats& stats)
      : writer_(writer), topology_(topology), encoding_(encoding), skip_texture_(skip_texture),
        chunk_bytes_(chunk_bytes), stats_(stats), subscribed_us_(unix_us()) {}

  // False once the client is gone.
  bool send(const SessionView& view) {
    if (view.id != session_) {
      session_ = view.id;
      mesh_version_ = texture_version_ = 0;
      if (!write_status(view)) return false;
      v1::AvatarUpdate u;
      u.set_session_id(view.id);
      *u.mutable_topology() = topology_;
      if (!write(u)) return false;
    } else if (!write_status(view)) {
      return false;
    }
    if (!view.version) return true;
    const PublishedVersion& pv = *view.version;
    const AvatarVersion& av = pv.avatar();
    if (av.mesh_version != mesh_version_) {
      v1::AvatarUpdate u;
      u.set_session_id(view.id);
      wire::fill_mesh(pv.encoded(encoding_), av.mesh_version, pv.ready_unix_us(), u.mutable_mesh());
      if (!write(u)) return false;
      // Versions made before this client subscribed measure its lateness, not delivery.
      if (pv.ready_unix_us() >= subscribed_us_) stats_.update_latency_ms.add((unix_us() - pv.ready_unix_us()) / 1e3);
      mesh_version_ = av.mesh_version;
    }
    if (av.textures && !skip_texture_ && av.texture_version != texture_version_) {
      for (const MaterialTexture& t : *av.textures)
        if (!write_texture(view.id, av.texture_version, t)) return false;
      texture_version_ = av.texture_version;
    }
    return true;
  }

 private:
  bool write_texture(const std::string& session, uint64_t version, const MaterialTexture& t) {
    const std::vector<uint8_t>& bytes = t.texture.bytes;
    for (size_t off = 0; off < bytes.size(); off += chunk_bytes_) {
      const size_t n = std::min(chunk_bytes_, bytes.size() - off);
      v1::AvatarUpdate u;
      u.set_session_id(session);
      v1::TextureChunk* c = u.mutable_texture();
      c->set_version(version);
      c->set_material(t.material);
      c->set_mime(t.texture.mime);
      c->set_total_size(bytes.size());
      c->set_offset(off);
      c->set_data(bytes.data() + off, n);
      c->set_last(off + n >= bytes.size());
      if (!write(u)) return false;
    }
    return true;
  }

  bool write_status(const SessionView& view) {
    v1::AvatarUpdate u;
    u.set_session_id(view.id);
    fill_status(view, u.mutable_status());
    return write(u);
  }
  bool write(const v1::AvatarUpdate& u) {
    if (!writer_->Write(u)) return false;
    ++stats_.updates_sent;
    return true;
  }

  grpc::ServerWriter<v1::AvatarUpdate>* writer_;
  const v1::Topology& topology_;
  wire::Encoding encoding_;
  bool skip_texture_;
  size_t chunk_bytes_;
  DaemonStats& stats_;
  int64_t subscribed_us_;
  std::string session_;
  uint64_t mesh_version_ = 0, texture_version_ = 0;
};

}  // namespace

HeadcastService::HeadcastService(const FaceModel& model, const AvatarTopology& topology, AvatarHub& hub,
                                 Pipeline& pipeline, DaemonStats& stats, std::string token, ServiceLimits limits)
    : model_(model), hub_(hub), pipeline_(pipeline), stats_(stats), token_(std::move(token)), limits_(limits) {
  wire::fill_topology(topology, &topology_message_);
}

grpc::Status HeadcastService::authorise(const grpc::ServerContext* ctx) const {
  if (token_.empty()) return grpc::Status::OK;
  const auto& md = ctx->client_metadata();
  auto it = md.find("authorization");
  if (it == md.end()) return {grpc::StatusCode::UNAUTHENTICATED, "missing 'authorization: Bearer <token>' metadata"};
  if (!same_secret(std::string(it->second.data(), it->second.size()), "Bearer " + token_))
    return {grpc::StatusCode::UNAUTHENTICATED, "wrong token"};
  return grpc::Status::OK;
}

grpc::Status HeadcastService::Subscribe(grpc::ServerContext* ctx, const v1::SubscribeRequest* req,
                                        grpc::ServerWriter<v1::AvatarUpdate>* writer) {
  if (grpc::Status s = authorise(ctx); !s.ok()) return s;
  wire::Encoding encoding = wire::Encoding::kInt16Delta;
  switch (req->encoding()) {
    case v1::POSITION_ENCODING_UNSPECIFIED: break;
    case v1::FLOAT32: encoding = wire::Encoding::kFloat32; break;
    case v1::INT16: encoding = wire::Encoding::kInt16; break;
    case v1::INT16_DELTA: encoding = wire::Encoding::kInt16Delta; break;
    default: return {grpc::StatusCode::INVALID_ARGUMENT, "unknown position encoding"};
  }
  const std::string& wanted = req->session_id();
  if (!wanted.empty() && !hub_.find(wanted)) return {grpc::StatusCode::NOT_FOUND, "no session '" + wanted + "'"};

  AvatarHub::Subscriber slot = hub_.subscribe();
  struct Leave {
    AvatarHub& hub;
    const AvatarHub::Subscriber& slot;
    ~Leave() { hub.unsubscribe(slot); }
  } leave{hub_, slot};
  HC_LOG_INFO("subscriber %s joined (%s)", ctx->peer().c_str(), wanted.empty() ? "following the kiosk" : wanted.c_str());

  SubscriberStream stream(writer, topology_message_, encoding, req->skip_texture(), limits_.chunk_bytes, stats_);
  while (!ctx->IsCancelled()) {
    std::optional<SessionPtr> woke = slot->take(kWake);
    if (slot->closed()) return shutting_down();
    if (!woke) continue;
    // A subscriber of one session reads that session's own latest view: the slot may hold
    // another session's (it only says that something changed).
    const SessionPtr view = wanted.empty() ? *woke : hub_.find(wanted);
    if (!view) return {grpc::StatusCode::NOT_FOUND, "session '" + wanted + "' was dropped"};
    if (!stream.send(*view)) {
      HC_LOG_INFO("subscriber %s left", ctx->peer().c_str());
      return {grpc::StatusCode::CANCELLED, "client went away"};
    }
    if (!wanted.empty() && view->state != SessionState::kLive) return grpc::Status::OK;
  }
  HC_LOG_INFO("subscriber %s cancelled", ctx->peer().c_str());
  return {grpc::StatusCode::CANCELLED, "cancelled"};
}

grpc::Status HeadcastService::GetAvatar(grpc::ServerContext* ctx, const v1::GetAvatarRequest* req,
                                        grpc::ServerWriter<v1::AvatarChunk>* writer) {
  if (grpc::Status s = authorise(ctx); !s.ok()) return s;
  SessionPtr view;
  if (req->session_id().empty()) {
    for (const SessionPtr& s : hub_.sessions())
      if (s->version && s->state != SessionState::kDiscarded) view = s;  // newest with a mesh
  } else {
    view = hub_.find(req->session_id());
  }
  if (!view || !view->version) return {grpc::StatusCode::NOT_FOUND, "no avatar yet"};
  const auto glb = view->version->glb(model_);
  for (size_t off = 0; off < glb->size(); off += limits_.chunk_bytes) {
    v1::AvatarChunk c;
    c.set_session_id(view->id);
    c.set_mesh_version(view->version->avatar().mesh_version);
    c.set_texture_version(view->version->avatar().texture_version);
    c.set_total_size(glb->size());
    c.set_offset(off);
    c.set_data(glb->data() + off, std::min(limits_.chunk_bytes, glb->size() - off));
    if (!writer->Write(c)) return {grpc::StatusCode::CANCELLED, "client went away"};
  }
  return grpc::Status::OK;
}

grpc::Status HeadcastService::PushFrames(grpc::ServerContext* ctx,
                                         grpc::ServerReaderWriter<v1::FrameAck, v1::PushedFrame>* stream) {
  if (grpc::Status s = authorise(ctx); !s.ok()) return s;
  HC_LOG_INFO("phone %s started pushing frames", ctx->peer().c_str());
  const auto min_interval = std::chrono::duration<double>(1.0 / limits_.max_push_fps);
  std::chrono::steady_clock::time_point last_accepted{};
  v1::PushedFrame frame;
  uint64_t accepted = 0, rejected = 0;
  while (stream->Read(&frame)) {
    v1::FrameAck ack;
    ack.set_sequence(frame.sequence());
    const auto now = std::chrono::steady_clock::now();
    const std::string& jpeg = frame.jpeg();
    cv::Mat bgr;
    if (jpeg.size() > limits_.max_push_frame_bytes) {
      ack.set_code(grpc::StatusCode::RESOURCE_EXHAUSTED);
      ack.set_message("frame of " + std::to_string(jpeg.size()) + " bytes is over the limit of " +
                      std::to_string(limits_.max_push_frame_bytes));
    } else if (now - last_accepted < min_interval) {
      ack.set_code(grpc::StatusCode::RESOURCE_EXHAUSTED);
      ack.set_message("frame dropped: over the rate limit of " + std::to_string(limits_.max_push_fps) + " fps");
    } else if (jpeg.size() < 4 || static_cast<uint8_t>(jpeg[0]) != 0xFF || static_cast<uint8_t>(jpeg[1]) != 0xD8 ||
               (bgr = cv::imdecode(cv::Mat(1, static_cast<int>(jpeg.size()), CV_8U, const_cast<char*>(jpeg.data())),
                                   cv::IMREAD_COLOR))
                   .empty()) {
      ack.set_code(grpc::StatusCode::INVALID_ARGUMENT);
      ack.set_message("not a decodable JPEG");
    } else {
      last_accepted = now;
      const int64_t ts = frame.timestamp_us() != 0
                             ? frame.timestamp_us()
                             : std::chrono::duration_cast<std::chrono::microseconds>(now.time_since_epoch()).count();
      pipeline_.push_source().push({bgr, ts, frame.sequence()});
      ack.set_code(grpc::StatusCode::OK);
    }
    if (ack.code() == grpc::StatusCode::OK) ++accepted, ++stats_.frames_pushed;
    else ++rejected, ++stats_.frames_rejected;
    if (!stream->Write(ack)) break;
  }
  HC_LOG_INFO("phone %s stopped pushing (%llu frames accepted, %llu refused)", ctx->peer().c_str(),
              static_cast<unsigned long long>(accepted), static_cast<unsigned long long>(rejected));
  return grpc::Status::OK;
}

grpc::Status HeadcastService::WatchPose(grpc::ServerContext* ctx, const v1::WatchPoseRequest*,
                                        grpc::ServerWriter<v1::Pose>* writer) {
  if (grpc::Status s = authorise(ctx); !s.ok()) return s;
  AvatarHub::PoseWatcher slot = hub_.watch_pose();
  struct Leave {
    AvatarHub& hub;
    const AvatarHub::PoseWatcher& slot;
    ~Leave() { hub.unwatch_pose(slot); }
  } leave{hub_, slot};
  while (!ctx->IsCancelled()) {
    std::optional<PoseSample> p = slot->take(kWake);
    if (slot->closed()) return shutting_down();
    if (!p) continue;
    v1::Pose msg;
    fill_pose(*p, &msg);
    if (!writer->Write(msg)) return {grpc::StatusCode::CANCELLED, "client went away"};
  }
  return {grpc::StatusCode::CANCELLED, "cancelled"};
}

grpc::Status HeadcastService::ListSessions(grpc::ServerContext* ctx, const v1::ListSessionsRequest*,
                                           v1::ListSessionsResponse* resp) {
  if (grpc::Status s = authorise(ctx); !s.ok()) return s;
  for (const SessionPtr& s : hub_.sessions()) fill_info(*s, resp->add_sessions());
  return grpc::Status::OK;
}

grpc::Status HeadcastService::ResetSession(grpc::ServerContext* ctx, const v1::ResetSessionRequest*,
                                           v1::SessionInfo* resp) {
  if (grpc::Status s = authorise(ctx); !s.ok()) return s;
  const SessionPtr s = pipeline_.reset_live();
  if (!s) return {grpc::StatusCode::FAILED_PRECONDITION, "no live session"};
  fill_info(*s, resp);
  resp->set_state(v1::DISCARDED);
  return grpc::Status::OK;
}

grpc::Status HeadcastService::FinaliseSession(grpc::ServerContext* ctx, const v1::FinaliseSessionRequest*,
                                              v1::SessionInfo* resp) {
  if (grpc::Status s = authorise(ctx); !s.ok()) return s;
  const SessionPtr s = pipeline_.finalise_live();
  if (!s) return {grpc::StatusCode::FAILED_PRECONDITION, "no live session"};
  fill_info(*s, resp);
  resp->set_state(v1::FINISHED);  // its file is written by the worker right after
  return grpc::Status::OK;
}

grpc::Status HeadcastService::GetStats(grpc::ServerContext* ctx, const v1::GetStatsRequest*, v1::Stats* r) {
  if (grpc::Status s = authorise(ctx); !s.ok()) return s;
  r->set_frames_captured(stats_.frames_captured);
  r->set_frames_tracked(stats_.frames_tracked);
  r->set_frames_dropped(stats_.frames_dropped);
  r->set_frames_pushed(stats_.frames_pushed);
  r->set_frames_rejected(stats_.frames_rejected);
  r->set_sessions_started(stats_.sessions_started);
  r->set_sessions_finished(stats_.sessions_finished);
  r->set_versions_published(stats_.versions_published);
  r->set_reconstructions(stats_.reconstructions);
  r->set_jobs_superseded(stats_.jobs_superseded);
  r->set_subscribers(stats_.subscribers);
  r->set_updates_sent(stats_.updates_sent);
  r->set_versions_skipped(stats_.versions_skipped);
  r->set_update_latency_p50_ms(stats_.update_latency_ms.percentile(0.5));
  r->set_update_latency_p99_ms(stats_.update_latency_ms.percentile(0.99));
  r->set_first_mesh_latency_ms(stats_.first_mesh_latency_ms);
  r->set_source(pipeline_.source_description());
  r->set_nats_connected(stats_.nats_connected);
  r->set_nats_outages(stats_.nats_outages);
  return grpc::Status::OK;
}

}  // namespace headcast::service
