#include "service/headcast_service.h"

#include <malloc.h>

#include <fstream>

#include "core/model/face_model.h"
#include "service/kiosk_follow.h"
#include "service/log.h"
#include "service/same_secret.h"
#include "service/session_messages.h"
#include "service/stats_report.h"
#include "service/unix_time.h"
#include "service/wire/avatar_messages.h"
#include "service/wire/chunked_messages.h"
#include "service/wire/push_limits.h"

namespace headcast::service {
namespace {

constexpr std::chrono::milliseconds kWake{
    200};  // how often a waiting stream checks for cancellation

grpc::Status shutting_down() {
  return {grpc::StatusCode::UNAVAILABLE, "headcastd is shutting down"};
}

// Writes one session view to a subscriber: what it has not seen yet, in the order the
// protocol promises (a new session's status and topology, then mesh, texture, and a known
// session's status after them).
class SubscriberStream {
 public:
  SubscriberStream(const HeadcastService::Writer<v1::AvatarUpdate>& writer,
                   const v1::Topology& topology, const v1::Topology& topology_without_rig,
                   wire::Encoding encoding, bool skip_texture, size_t chunk_bytes,
                   DaemonStats& stats)
      : writer_(writer),
        topology_(topology),
        topology_without_rig_(topology_without_rig),
        encoding_(encoding),
        skip_texture_(skip_texture),
        chunk_bytes_(chunk_bytes),
        stats_(stats),
        subscribed_us_(unix_us()) {}

  // False once the client is gone.
  bool send(const SessionView& view) {
    const bool new_session = view.id != session_;
    if (new_session) {
      session_ = view.id;
      mesh_version_ = texture_version_ = 0;
      if (!write_status(view)) return false;
      v1::AvatarUpdate u;
      u.set_session_id(view.id);
      // The rig (2.6 MB) once per stream: the same for every session, and resending it
      // with every session delayed the mesh behind it for every kiosk follower.
      *u.mutable_topology() = rig_sent_ ? topology_without_rig_ : topology_;
      if (!write(u)) return false;
      rig_sent_ = true;
    }
    // A session already on this stream gets its status after the data, as the relay sends
    // it: a final status (FINISHED) then follows its final mesh and texture, and a client
    // that stops at it (headcast watch --exit-when-finished) has them. Sent before them, a
    // finish that woke the stream with the last texture cut that texture off.
    if (view.version && !write_version(view)) return false;
    return new_session || write_status(view);
  }

 private:
  bool write_version(const SessionView& view) {
    const PublishedVersion& pv = *view.version;
    const AvatarVersion& av = pv.avatar();
    if (av.mesh_version != mesh_version_) {
      v1::AvatarUpdate u;
      u.set_session_id(view.id);
      wire::fill_mesh(pv.encoded(encoding_), av.mesh_version, pv.ready_unix_us(), u.mutable_mesh());
      if (!write(u)) return false;
      // Versions made before this client subscribed measure its lateness, not delivery.
      if (pv.ready_unix_us() >= subscribed_us_)
        stats_.update_latency_ms.add((unix_us() - pv.ready_unix_us()) / 1e3);
      mesh_version_ = av.mesh_version;
    }
    if (av.textures && !skip_texture_ && av.texture_version != texture_version_) {
      for (const MaterialTexture& t : *av.textures)
        if (!write_texture(view.id, av.texture_version, t)) return false;
      texture_version_ = av.texture_version;
    }
    return true;
  }

  bool write_texture(const std::string& session, uint64_t version, const MaterialTexture& t) {
    const std::vector<uint8_t>& bytes = t.texture.bytes;
    return wire::write_texture_chunks(session, version, t.material, t.texture.mime, bytes.data(),
                                      bytes.size(), chunk_bytes_,
                                      [this](const v1::AvatarUpdate& u) { return write(u); });
  }

  bool write_status(const SessionView& view) {
    v1::AvatarUpdate u;
    u.set_session_id(view.id);
    fill_status(view, u.mutable_status());
    return write(u);
  }
  bool write(const v1::AvatarUpdate& u) {
    if (!writer_(u)) return false;
    ++stats_.updates_sent;
    return true;
  }

  const HeadcastService::Writer<v1::AvatarUpdate>& writer_;
  const v1::Topology& topology_;
  const v1::Topology& topology_without_rig_;
  bool rig_sent_ = false;
  wire::Encoding encoding_;
  bool skip_texture_;
  size_t chunk_bytes_;
  DaemonStats& stats_;
  int64_t subscribed_us_;
  std::string session_;
  uint64_t mesh_version_ = 0, texture_version_ = 0;
};

}  // namespace

HeadcastService::HeadcastService(const FaceModel& model, const AvatarTopology& topology,
                                 AvatarHub& hub, Pipeline& pipeline, DaemonStats& stats,
                                 std::string token, ServiceLimits limits)
    : model_(model),
      hub_(hub),
      pipeline_(pipeline),
      stats_(stats),
      token_(std::move(token)),
      limits_(limits),
      boundary_(stats.exceptions_caught) {
  wire::fill_topology(topology, &topology_message_);
  topology_without_rig_ = topology_message_;
  topology_without_rig_.clear_expression_basis();
}

template <typename F>
grpc::Status HeadcastService::guarded(const char* name, grpc::ServerContext* ctx, F&& body) {
  // A call whose deadline has passed is not started: its client has given up already.
  if (ctx->deadline() <= std::chrono::system_clock::now())
    return {grpc::StatusCode::DEADLINE_EXCEEDED,
            std::string(name) + ": the deadline passed before it started"};
  try {
    if (grpc::Status s = authorise(ctx); !s.ok()) return s;
    return body();
  } catch (...) {
    boundary_.report(name, std::current_exception());
    return {grpc::StatusCode::INTERNAL,
            std::string(name) + ": internal error (logged by headcastd); the daemon goes on"};
  }
}

grpc::Status HeadcastService::find_session(const std::string& id, SessionPtr& out) {
  switch (check_session_id(id)) {
    case IdCheck::kOk:
      break;
    case IdCheck::kTooLong:  // no session has such an id: say so, without echoing all of it
      ++stats_.requests_invalid;
      return {grpc::StatusCode::NOT_FOUND, "no session '" + quote(id) + "' (ids are at most " +
                                               std::to_string(kMaxSessionIdLength) +
                                               " characters)"};
    case IdCheck::kBadCharacters:
      ++stats_.requests_invalid;
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "session id '" + quote(id) + "' has characters other than A-Z a-z 0-9 . _ -"};
  }
  out = hub_.find(id);
  if (!out) return {grpc::StatusCode::NOT_FOUND, "no session '" + quote(id) + "'"};
  return grpc::Status::OK;
}

grpc::Status HeadcastService::over_peer_limit(const char* what, const std::string& peer,
                                              int limit) {
  ++stats_.streams_refused;
  static capture::RateLimitedLog log_limit;
  uint64_t suppressed = 0;
  if (log_limit.should_log(suppressed))
    HC_LOG_WARN(
        "refused a %s stream from %s: it has %d open (the per-peer limit)%s", what,
        quote(peer).c_str(), limit,
        suppressed ? (" (" + std::to_string(suppressed) + " more not logged)").c_str() : "");
  return {grpc::StatusCode::RESOURCE_EXHAUSTED, std::string("too many concurrent ") + what +
                                                    " streams from this peer (limit " +
                                                    std::to_string(limit) + ")"};
}

grpc::Status HeadcastService::authorise(const grpc::ServerContext* ctx) const {
  const auto& md = ctx->client_metadata();
  auto it = md.find("authorization");
  if (it == md.end()) return check_token(nullptr);
  const std::string presented(it->second.data(), it->second.size());
  return check_token(&presented);
}

grpc::Status HeadcastService::check_token(const std::string* authorization) const {
  if (token_.empty()) return grpc::Status::OK;
  if (authorization == nullptr)
    return {grpc::StatusCode::UNAUTHENTICATED, "missing 'authorization: Bearer <token>' metadata"};
  if (!same_secret(*authorization, "Bearer " + token_))
    return {grpc::StatusCode::UNAUTHENTICATED, "wrong token"};
  return grpc::Status::OK;
}

grpc::Status HeadcastService::Subscribe(grpc::ServerContext* ctx, const v1::SubscribeRequest* req,
                                        grpc::ServerWriter<v1::AvatarUpdate>* writer) {
  return guarded("Subscribe", ctx, [&] {
    return subscribe_stream(
        *req, ctx->peer(), [ctx] { return ctx->IsCancelled(); },
        [writer](const v1::AvatarUpdate& u) { return writer->Write(u); });
  });
}

grpc::Status HeadcastService::subscribe_stream(const v1::SubscribeRequest& request,
                                               const std::string& peer_name,
                                               const Cancelled& cancelled,
                                               const Writer<v1::AvatarUpdate>& writer) {
  const v1::SubscribeRequest* req = &request;
  wire::Encoding encoding = wire::Encoding::kInt16Delta;
  switch (req->encoding()) {
    case v1::POSITION_ENCODING_UNSPECIFIED:
      break;
    case v1::FLOAT32:
      encoding = wire::Encoding::kFloat32;
      break;
    case v1::INT16:
      encoding = wire::Encoding::kInt16;
      break;
    case v1::INT16_DELTA:
      encoding = wire::Encoding::kInt16Delta;
      break;
    default:
      return {grpc::StatusCode::INVALID_ARGUMENT, "unknown position encoding"};
  }
  const std::string& wanted = req->session_id();
  SessionPtr found;
  if (!wanted.empty())
    if (grpc::Status s = find_session(wanted, found); !s.ok()) return s;
  const PeerSlot peer(peers_, "Subscribe", peer_host(peer_name), limits_.max_subscribers_per_peer);
  if (!peer.held())
    return over_peer_limit("Subscribe", peer_name, limits_.max_subscribers_per_peer);

  AvatarHub::Subscriber slot = hub_.subscribe();
  struct Leave {
    AvatarHub& hub;
    const AvatarHub::Subscriber& slot;
    ~Leave() { hub.unsubscribe(slot); }
  } leave{hub_, slot};
  HC_LOG_INFO("subscriber %s joined (%s)", peer_name.c_str(),
              wanted.empty() ? "following the kiosk" : wanted.c_str());

  SubscriberStream stream(writer, topology_message_, topology_without_rig_, encoding,
                          req->skip_texture(), limits_.chunk_bytes, stats_);
  KioskFollow follow;  // without a session id: which sessions, in which order
  while (!cancelled()) {
    std::optional<SessionPtr> woke = slot->take(kWake);
    if (slot->closed()) return shutting_down();
    if (!woke) continue;
    if (wanted.empty()) {
      for (const SessionPtr& view : follow.on_wake(*woke, hub_.sessions()))
        if (!stream.send(*view)) {
          HC_LOG_INFO("subscriber %s left", peer_name.c_str());
          return {grpc::StatusCode::CANCELLED, "client went away"};
        }
      continue;
    }
    // A subscriber of one session reads that session's own latest view: the slot may hold
    // another session's (it only says that something changed).
    const SessionPtr view = hub_.find(wanted);
    if (!view) return {grpc::StatusCode::NOT_FOUND, "session '" + quote(wanted) + "' was dropped"};
    if (!stream.send(*view)) {
      HC_LOG_INFO("subscriber %s left", peer_name.c_str());
      return {grpc::StatusCode::CANCELLED, "client went away"};
    }
    if (view->state != SessionState::kLive) return grpc::Status::OK;
  }
  HC_LOG_INFO("subscriber %s cancelled", peer_name.c_str());
  return {grpc::StatusCode::CANCELLED, "cancelled"};
}

grpc::Status HeadcastService::GetAvatar(grpc::ServerContext* ctx, const v1::GetAvatarRequest* req,
                                        grpc::ServerWriter<v1::AvatarChunk>* writer) {
  return guarded("GetAvatar", ctx, [&] {
    return get_avatar_stream(
        *req, ctx->peer(), [ctx] { return ctx->IsCancelled(); },
        [writer](const v1::AvatarChunk& c) { return writer->Write(c); });
  });
}

grpc::Status HeadcastService::get_avatar_stream(const v1::GetAvatarRequest& request,
                                                const std::string& peer_name,
                                                const Cancelled& cancelled,
                                                const Writer<v1::AvatarChunk>& writer) {
  const v1::GetAvatarRequest* req = &request;
  SessionPtr view;
  if (req->session_id().empty()) {
    for (const SessionPtr& s : hub_.sessions())
      if (s->version && s->state != SessionState::kDiscarded) view = s;  // newest with a mesh
  } else if (grpc::Status s = find_session(req->session_id(), view); !s.ok()) {
    return s;
  }
  if (!view || !view->version) return {grpc::StatusCode::NOT_FOUND, "no avatar yet"};
  const PeerSlot peer(peers_, "GetAvatar", peer_host(peer_name), limits_.max_get_avatar_per_peer);
  if (!peer.held()) return over_peer_limit("GetAvatar", peer_name, limits_.max_get_avatar_per_peer);
  // The last of a burst of calls hands the chunk buffers back to the system: glibc keeps
  // freed memory in its arenas otherwise, and resident memory would stay raised.
  ++get_avatar_active_;
  struct Trim {
    std::atomic<int>& active;
    ~Trim() {
      if (--active == 0) malloc_trim(0);
    }
  } trim{get_avatar_active_};

  // Over all peers, only a few calls send at once (service/transfer_gate.h): memory stays
  // bounded however many hosts ask at the same moment.
  const TransferGate::Pass pass(avatar_transfers_, cancelled);
  if (!pass.held()) return {grpc::StatusCode::CANCELLED, "cancelled or past its deadline"};

  auto chunk = [&](uint64_t total, uint64_t off, std::string&& data) {
    v1::AvatarChunk c;
    c.set_session_id(view->id);
    c.set_mesh_version(view->version->avatar().mesh_version);
    c.set_texture_version(view->version->avatar().texture_version);
    c.set_total_size(total);
    c.set_offset(off);
    c.set_data(std::move(data));
    return writer(c);
  };
  // A finished session's avatar is streamed from its file, one chunk in memory at a time;
  // a live one from the version's GLB, encoded once and shared by every call.
  if (!view->glb_path.empty()) {
    std::ifstream in(view->glb_path, std::ios::binary | std::ios::ate);
    if (in) {
      const uint64_t total = static_cast<uint64_t>(in.tellg());
      in.seekg(0);
      for (uint64_t off = 0; off < total; off += limits_.chunk_bytes) {
        if (cancelled()) return {grpc::StatusCode::CANCELLED, "cancelled or past its deadline"};
        std::string data(std::min<uint64_t>(limits_.chunk_bytes, total - off), '\0');
        if (!in.read(data.data(), static_cast<std::streamsize>(data.size())))
          return {grpc::StatusCode::UNAVAILABLE, "the avatar's file could not be read; try again"};
        if (!chunk(total, off, std::move(data)))
          return {grpc::StatusCode::CANCELLED, "client went away"};
      }
      return grpc::Status::OK;
    }
    // The file is gone (retention, an operator): fall back to the version in memory.
  }
  const auto glb = view->version->glb(model_);
  bool gave_up = false;  // cancelled or past the deadline, rather than gone
  const bool sent = wire::send_in_chunks(glb->data(), glb->size(), limits_.chunk_bytes,
                                         [&](size_t off, const char* piece, size_t n) {
                                           if (cancelled()) return !(gave_up = true);
                                           return chunk(glb->size(), off, std::string(piece, n));
                                         });
  if (!sent)
    return {grpc::StatusCode::CANCELLED,
            gave_up ? "cancelled or past its deadline" : "client went away"};
  return grpc::Status::OK;
}

grpc::Status HeadcastService::PushFrames(
    grpc::ServerContext* ctx, grpc::ServerReaderWriter<v1::FrameAck, v1::PushedFrame>* stream) {
  return guarded("PushFrames", ctx, [&] {
    // The limits go out before the first frame (initial metadata, service/wire/push_limits.h),
    // so a client paces itself from its first frame instead of learning the rate from a
    // refusal. (The phone page in the browser sends one frame at a time and backs off on
    // a rate refusal.)
    ctx->AddInitialMetadata(wire::kPushMaxFpsMetadata, std::to_string(limits_.max_push_fps));
    ctx->AddInitialMetadata(wire::kPushMaxFrameBytesMetadata,
                            std::to_string(limits_.max_push_frame_bytes));
    stream->SendInitialMetadata();
    return push_frames_stream(
        ctx->peer(), [stream](v1::PushedFrame& f) { return stream->Read(&f); },
        [stream](const v1::FrameAck& a) { return stream->Write(a); });
  });
}

grpc::Status HeadcastService::push_frames_stream(const std::string& peer_name,
                                                 const Reader<v1::PushedFrame>& read,
                                                 const Writer<v1::FrameAck>& write) {
  const PeerSlot peer(peers_, "PushFrames", peer_host(peer_name),
                      limits_.max_push_streams_per_peer);
  if (!peer.held())
    return over_peer_limit("PushFrames", peer_name, limits_.max_push_streams_per_peer);
  HC_LOG_INFO("phone %s started pushing frames", peer_name.c_str());
  // The camera path's decoder (capture/frame_decode.h): header first, pixel limit before
  // allocation, truncated data refused; its refusals are counted per reason here.
  PushFrameFilter filter({limits_.max_push_frame_bytes, limits_.max_push_fps, limits_.push_decode},
                         &stats_.push_refusals);
  v1::PushedFrame frame;
  uint64_t accepted = 0, rejected = 0;
  while (read(frame)) {
    v1::FrameAck ack;
    ack.set_sequence(frame.sequence());
    try {
      push_one(frame, filter, ack);
    } catch (...) {
      // A frame that makes OpenCV or the allocator throw is this frame's problem only.
      const std::string what = boundary_.report("PushFrames frame", std::current_exception());
      ack.set_code(grpc::StatusCode::INTERNAL);
      ack.set_message("frame dropped: internal error (" + quote(what) + ")");
    }
    if (ack.code() == grpc::StatusCode::OK)
      ++accepted, ++stats_.frames_pushed;
    else
      ++rejected, ++stats_.frames_rejected;
    if (!write(ack)) break;
  }
  HC_LOG_INFO("phone %s stopped pushing (%llu frames accepted, %llu refused)", peer_name.c_str(),
              static_cast<unsigned long long>(accepted), static_cast<unsigned long long>(rejected));
  return grpc::Status::OK;
}

void HeadcastService::push_one(const v1::PushedFrame& frame, PushFrameFilter& filter,
                               v1::FrameAck& ack) {
  capture::Frame decoded;
  if (filter.check(frame, std::chrono::steady_clock::now(), decoded, ack)) {
    pipeline_.push_source().push(std::move(decoded));
    return;
  }
  const capture::Refusal r = filter.decoder_refusal();
  if (r == capture::Refusal::kNone) return;  // the byte or rate limit: said in the ack
  uint64_t suppressed = 0;
  if (push_refusal_log_[static_cast<int>(r)].should_log(suppressed))
    HC_LOG_WARN("PushFrames: frame %llu refused (%s): %s%s",
                static_cast<unsigned long long>(frame.sequence()), capture::refusal_name(r),
                ack.message().c_str(),
                suppressed
                    ? (" (" + std::to_string(suppressed) + " more of this kind not logged)").c_str()
                    : "");
}

grpc::Status HeadcastService::WatchPose(grpc::ServerContext* ctx, const v1::WatchPoseRequest*,
                                        grpc::ServerWriter<v1::Pose>* writer) {
  return guarded("WatchPose", ctx, [&]() -> grpc::Status {
    return watch_pose_stream(
        ctx->peer(), [ctx] { return ctx->IsCancelled(); },
        [writer](const PoseSample& p) {
          v1::Pose msg;
          fill_pose(p, &msg);
          return writer->Write(msg);
        });
  });
}

grpc::Status HeadcastService::watch_pose_stream(const std::string& peer_name,
                                                const Cancelled& cancelled,
                                                const Writer<PoseSample>& writer) {
  const PeerSlot peer(peers_, "WatchPose", peer_host(peer_name), limits_.max_subscribers_per_peer);
  if (!peer.held())
    return over_peer_limit("WatchPose", peer_name, limits_.max_subscribers_per_peer);
  AvatarHub::PoseWatcher slot = hub_.watch_pose();
  struct Leave {
    AvatarHub& hub;
    const AvatarHub::PoseWatcher& slot;
    ~Leave() { hub.unwatch_pose(slot); }
  } leave{hub_, slot};
  while (!cancelled()) {
    std::optional<PoseSample> p = slot->take(kWake);
    if (slot->closed()) return shutting_down();
    if (!p) continue;
    if (!writer(*p)) return {grpc::StatusCode::CANCELLED, "client went away"};
  }
  return {grpc::StatusCode::CANCELLED, "cancelled"};
}

grpc::Status HeadcastService::ListSessions(grpc::ServerContext* ctx, const v1::ListSessionsRequest*,
                                           v1::ListSessionsResponse* resp) {
  return guarded("ListSessions", ctx, [&]() -> grpc::Status {
    for (const SessionPtr& s : hub_.sessions()) fill_info(*s, resp->add_sessions());
    return grpc::Status::OK;
  });
}

grpc::Status HeadcastService::ResetSession(grpc::ServerContext* ctx, const v1::ResetSessionRequest*,
                                           v1::SessionInfo* resp) {
  return guarded("ResetSession", ctx, [&]() -> grpc::Status {
    const SessionPtr s = pipeline_.reset_live();
    if (!s) return {grpc::StatusCode::FAILED_PRECONDITION, "no live session"};
    fill_info(*s, resp);
    resp->set_state(v1::DISCARDED);
    return grpc::Status::OK;
  });
}

grpc::Status HeadcastService::FinaliseSession(grpc::ServerContext* ctx,
                                              const v1::FinaliseSessionRequest*,
                                              v1::SessionInfo* resp) {
  return guarded("FinaliseSession", ctx, [&]() -> grpc::Status {
    const SessionPtr s = pipeline_.finalise_live();
    if (!s) return {grpc::StatusCode::FAILED_PRECONDITION, "no live session"};
    fill_info(*s, resp);
    resp->set_state(v1::FINISHED);  // its file is written by the worker right after
    return grpc::Status::OK;
  });
}

grpc::Status HeadcastService::GetStats(grpc::ServerContext* ctx, const v1::GetStatsRequest*,
                                       v1::Stats* r) {
  return guarded("GetStats", ctx, [&]() -> grpc::Status {
    fill_stats(stats_, pipeline_.source_description(), r);
    return grpc::Status::OK;
  });
}

}  // namespace headcast::service
