#pragma once
// The headcast.v1.Headcast service (proto/headcast/v1/headcast.proto) over the sync gRPC
// API: every streaming call runs on its own gRPC thread, which is what lets each
// subscriber write at its own pace (see AvatarHub). Modelled on gRPC's route_guide.
#include <array>
#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "headcast/v1/headcast.grpc.pb.h"
#include "service/avatar_hub.h"
#include "service/defaults.h"
#include "service/error_boundary.h"
#include "service/pipeline.h"
#include "service/push_frame_filter.h"
#include "service/request_checks.h"
#include "service/transfer_gate.h"
#include "service/wire/chunked_messages.h"

namespace headcast::service {

struct ServiceLimits {
  size_t max_push_frame_bytes = kDefaultMaxPushFrameBytes;
  double max_push_fps = 60;               // faster frames are refused, not queued
  size_t chunk_bytes = wire::kChunkBytes;  // texture and GLB pieces (service/wire/chunked_messages.h)
  capture::DecodeLimits push_decode;      // pixel limit of pushed frames (4096x4096)
  // Concurrent streams per peer host (0: no limit); over it: RESOURCE_EXHAUSTED.
  int max_subscribers_per_peer = 200, max_get_avatar_per_peer = 4, max_push_streams_per_peer = 2;
  // GetAvatar calls sending at once over all peers (0: no limit); the rest wait their turn.
  int max_avatar_transfers = 8;
};

class HeadcastService final : public v1::Headcast::Service {
 public:
  // token empty: no authentication.
  HeadcastService(const FaceModel& model, const AvatarTopology& topology, AvatarHub& hub, Pipeline& pipeline,
                  DaemonStats& stats, std::string token, ServiceLimits limits);

  grpc::Status Subscribe(grpc::ServerContext* ctx, const v1::SubscribeRequest* req,
                         grpc::ServerWriter<v1::AvatarUpdate>* writer) override;
  grpc::Status GetAvatar(grpc::ServerContext* ctx, const v1::GetAvatarRequest* req,
                         grpc::ServerWriter<v1::AvatarChunk>* writer) override;
  grpc::Status PushFrames(grpc::ServerContext* ctx,
                          grpc::ServerReaderWriter<v1::FrameAck, v1::PushedFrame>* stream) override;
  grpc::Status WatchPose(grpc::ServerContext* ctx, const v1::WatchPoseRequest* req,
                         grpc::ServerWriter<v1::Pose>* writer) override;
  grpc::Status ListSessions(grpc::ServerContext* ctx, const v1::ListSessionsRequest* req,
                            v1::ListSessionsResponse* resp) override;
  grpc::Status ResetSession(grpc::ServerContext* ctx, const v1::ResetSessionRequest* req,
                            v1::SessionInfo* resp) override;
  grpc::Status FinaliseSession(grpc::ServerContext* ctx, const v1::FinaliseSessionRequest* req,
                               v1::SessionInfo* resp) override;
  grpc::Status GetStats(grpc::ServerContext* ctx, const v1::GetStatsRequest* req, v1::Stats* resp) override;

  // The streaming calls without gRPC around them, so that the browser transport
  // (service/http/, a WebSocket per call) runs the very same code: the same checks,
  // per-peer limits, hub slots and counters. `peer` is named as gRPC names peers
  // ("ipv4:127.0.0.1:5555"), `cancelled` is polled while waiting, and a Writer returns
  // false once the client has gone; a Reader false at the end of the client's stream.
  using Cancelled = std::function<bool()>;
  template <typename M>
  using Writer = std::function<bool(const M&)>;
  template <typename M>
  using Reader = std::function<bool(M&)>;
  // The token check of every call: `authorization` is the presented header value
  // ("Bearer <token>"), null when none came.
  grpc::Status check_token(const std::string* authorization) const;
  grpc::Status subscribe_stream(const v1::SubscribeRequest& req, const std::string& peer,
                                const Cancelled& cancelled, const Writer<v1::AvatarUpdate>& write);
  grpc::Status get_avatar_stream(const v1::GetAvatarRequest& req, const std::string& peer,
                                 const Cancelled& cancelled, const Writer<v1::AvatarChunk>& write);
  grpc::Status push_frames_stream(const std::string& peer, const Reader<v1::PushedFrame>& read,
                                  const Writer<v1::FrameAck>& write);
  // Poses as the hub has them (with the frame, for the kiosk page's camera view).
  grpc::Status watch_pose_stream(const std::string& peer, const Cancelled& cancelled,
                                 const Writer<PoseSample>& write);
  // Where the browser transport reports what its handlers throw (the same counter).
  ErrorBoundary& error_boundary() { return boundary_; }
  // A finished or live session by id, or (empty id) the newest one; null if unknown.
  SessionPtr session(const std::string& id) const {
    return id.empty() ? hub_.latest() : hub_.find(id);
  }

 private:
  grpc::Status authorise(const grpc::ServerContext* ctx) const;
  // Every handler's boundary, written once: the deadline, the token (authorise), then
  // `body`; whatever it throws becomes INTERNAL (counted and logged, rate-limited), never a
  // dead process. The token is checked here rather than by a grpc::AuthMetadataProcessor:
  // gRPC attaches one only to TLS credentials (InsecureServerCredentials asserts on
  // SetAuthMetadataProcessor), it would also guard the health service, which load
  // balancers probe without a token, and the browser API (service/http/) calls these
  // handlers without gRPC and checks the same token through check_token().
  template <typename F>
  grpc::Status guarded(const char* name, grpc::ServerContext* ctx, F&& body);
  // Finds a session by a client's id: NOT_FOUND / INVALID_ARGUMENT quoting at most 64 characters.
  grpc::Status find_session(const std::string& id, SessionPtr& out);
  grpc::Status over_peer_limit(const char* what, const std::string& peer, int limit);
  void push_one(const v1::PushedFrame& frame, PushFrameFilter& filter, v1::FrameAck& ack);

  const FaceModel& model_;
  AvatarHub& hub_;
  Pipeline& pipeline_;
  DaemonStats& stats_;
  const std::string token_;
  const ServiceLimits limits_;
  v1::Topology topology_message_;  // built once: the same for every session
  // The same without expression_basis: for the later sessions of a stream that was sent the
  // rig already (it does not depend on the identity; proto: Topology.expression_basis).
  v1::Topology topology_without_rig_;
  ErrorBoundary boundary_;
  PeerLimits peers_;
  std::array<capture::RateLimitedLog, capture::kNumRefusals>
      push_refusal_log_;  // per reason, daemon-wide
  std::atomic<int> get_avatar_active_{0};
  TransferGate avatar_transfers_{limits_.max_avatar_transfers};
};

}  // namespace headcast::service
