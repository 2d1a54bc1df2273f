#pragma once
// The kiosk's side of the fleet (`headcastd --publish nats://... --kiosk NAME`): every
// session event and avatar version goes to NATS JetStream as the headcast.v1 messages
// (layout in fleet_subjects.h), finished GLBs into an object store bucket.
//
// It never slows the pipeline: it is one more AvatarHub subscriber with ONE latest-wins
// slot, on its own thread. The slot only rings the bell; the thread then publishes, for
// every session the hub keeps, what NATS has not got yet (so a session's final view that
// the next session's first view replaced in the slot is still published). While NATS is
// unreachable the kiosk works on locally; when it returns, the whole current state is
// published again (every subject holds one message, so repeating is harmless).
#include <atomic>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "core/avatar/avatar_topology.h"
#include "service/avatar_hub.h"
#include "service/nats/fleet_subjects.h"
#include "service/nats/nats_connection.h"
#include "service/nats/publish_config.h"

namespace headcast::service {

struct PublisherCounters {
  std::atomic<uint64_t> messages{0}, bytes{0}, failures{0}, republished{0}, glbs_stored{0};
};

class NatsPublisher {
 public:
  // token: the daemon's bearer token ("" for none); the relays enforce it for this kiosk
  // (they see only its SHA-256). Throws headcast::Error on settings NATS refuses.
  NatsPublisher(const PublishConfig& c, AvatarHub& hub, const FaceModel& model,
                const AvatarTopology& topology, const std::string& token, DaemonStats& stats);
  ~NatsPublisher();
  // Publishes what is left (the final session), then stops. Idempotent.
  void stop();
  const PublisherCounters& counters() const { return counters_; }
  bool connected() const { return nats_->connected(); }

 private:
  struct Sent {  // what NATS has of one session
    std::string info, status;
    bool topology = false, glb = false;
    uint64_t mesh_version = 0, texture_version = 0;
  };
  void run();
  bool publish_session(const SessionView& view, Sent& sent);  // false on a NATS failure
  bool publish(const std::string& subject, const std::string& payload);
  bool ensure_stream();
  void publish_pose(const PoseSample& p);

  PublishConfig config_;
  AvatarHub& hub_;
  const FaceModel& model_;
  std::string
      topology_bytes_;  // one AvatarUpdate{topology} without the session id, serialized once
  std::string auth_;
  DaemonStats& stats_;
  PublisherCounters counters_;
  AvatarHub::Subscriber doorbell_;
  AvatarHub::PoseWatcher poses_;
  std::atomic<bool> resync_{true}, stopping_{false};
  std::unique_ptr<fleet::NatsConnection> nats_;
  std::map<std::string, Sent> sent_;
  std::chrono::steady_clock::time_point last_pose_{};
  std::thread thread_;
};

}  // namespace headcast::service
