#pragma once
// The headcast.v1.Headcast service (proto/headcast/v1/headcast.proto) over the sync gRPC
// API: every streaming call runs on its own gRPC thread, which is what lets each
// subscriber write at its own pace (see AvatarHub). Modelled on gRPC's route_guide.
#include <memory>
#include <string>

#include "headcast/v1/headcast.grpc.pb.h"
#include "service/avatar_hub.h"
#include "service/pipeline.h"

namespace headcast::service {

struct ServiceLimits {
  size_t max_push_frame_bytes = 2 << 20;  // a 1080p JPEG is ~0.5 MB
  double max_push_fps = 60;               // faster frames are refused, not queued
  size_t chunk_bytes = 1 << 20;           // texture and GLB chunks (gRPC's limit is 4 MiB)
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

 private:
  grpc::Status authorise(const grpc::ServerContext* ctx) const;

  const FaceModel& model_;
  AvatarHub& hub_;
  Pipeline& pipeline_;
  DaemonStats& stats_;
  const std::string token_;
  const ServiceLimits limits_;
  v1::Topology topology_message_;  // built once: the same for every session
};

}  // namespace headcast::service
