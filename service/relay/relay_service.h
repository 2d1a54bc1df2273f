#pragma once
// headcast.v1 as a relay serves it (`headcast relay`): Subscribe, GetAvatar and
// ListSessions of any kiosk of the fleet, read from NATS; GetStats with the relay's own
// counters. Every request names its kiosk (the `kiosk` field). The kiosk's own bearer
// token is enforced: the kiosk announces its SHA-256 on NATS (headcast.<kiosk>.auth), so
// a relay needs no copy of any token. The other calls (PushFrames, ResetSession, ...)
// belong to the kiosk itself and stay UNIMPLEMENTED here.
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "headcast/v1/headcast.grpc.pb.h"
#include "service/latency_recorder.h"
#include "service/nats/nats_connection.h"
#include "service/relay/kiosk_mirror.h"

namespace headcast::relay {

struct RelayCounters {
  std::atomic<uint64_t> updates_sent{0}, subscribers{0};
  service::LatencyRecorder latency_ms;  // mesh ready at the kiosk -> written by this relay
};

class RelayService final : public v1::Headcast::Service {
 public:
  RelayService(fleet::NatsConnection& nats, std::string glb_bucket);
  ~RelayService() override;

  grpc::Status Subscribe(grpc::ServerContext* ctx, const v1::SubscribeRequest* req,
                         grpc::ServerWriter<v1::AvatarUpdate>* writer) override;
  grpc::Status GetAvatar(grpc::ServerContext* ctx, const v1::GetAvatarRequest* req,
                         grpc::ServerWriter<v1::AvatarChunk>* writer) override;
  grpc::Status ListSessions(grpc::ServerContext* ctx, const v1::ListSessionsRequest* req,
                            v1::ListSessionsResponse* resp) override;
  grpc::Status GetStats(grpc::ServerContext* ctx, const v1::GetStatsRequest* req,
                        v1::Stats* resp) override;

  void resubscribe_all();  // NATS came back
  void shutdown();         // ends every stream with UNAVAILABLE
  const RelayCounters& counters() const { return counters_; }

 private:
  // The kiosk's mirror, made on first use; an error status if the kiosk is unknown, NATS
  // is down or the caller's token is not the kiosk's.
  grpc::Status open(const grpc::ServerContext* ctx, const std::string& kiosk,
                    std::shared_ptr<KioskMirror>& out);
  std::shared_ptr<const std::vector<uint8_t>> finished_glb(const std::string& kiosk,
                                                           const std::string& session);

  fleet::NatsConnection& nats_;
  const std::string glb_bucket_;
  std::mutex mirrors_mutex_;
  std::map<std::string, std::shared_ptr<KioskMirror>> mirrors_;
  std::mutex glb_mutex_;
  std::map<std::string, std::shared_ptr<const std::vector<uint8_t>>> glbs_;  // a few recent ones
  std::atomic<bool> shut_down_{false};
  RelayCounters counters_;
};

}  // namespace headcast::relay
