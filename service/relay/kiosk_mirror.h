#pragma once
// One kiosk's current state as a relay reads it from NATS (layout: service/nats/fleet_subjects.h).
// A JetStream consumer that starts with the last message of every subject (so a relay that
// starts late, or comes back, has the full state at once) and then follows the stream.
// Each change makes a new immutable RelaySession that goes into every subscriber's ONE
// latest-wins slot, exactly as the daemon's AvatarHub does: a slow client skips versions,
// nobody waits for it, and the relay itself holds no per-client queue.
#include <nats/nats.h>

#include <atomic>
#include <condition_variable>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/avatar/avatar_topology.h"
#include "headcast/v1/headcast.pb.h"
#include "service/latest_slot.h"

namespace headcast::relay {

// The mesh as the kiosk sent it (INT16_DELTA) and, made on first request, the other encodings.
class RelayMesh {
 public:
  explicit RelayMesh(v1::MeshUpdate m) : delta_(std::move(m)) {}
  uint64_t version() const { return delta_.version(); }
  int64_t ready_unix_us() const { return delta_.ready_unix_us(); }
  const v1::MeshUpdate& delta() const { return delta_; }
  // The mesh in `encoding` (decoded and re-encoded once, then shared).
  std::shared_ptr<const v1::MeshUpdate> in(v1::PositionEncoding encoding,
                                           const AvatarTopology& topology) const;
  std::vector<float> positions(const AvatarTopology& topology) const;

 private:
  v1::MeshUpdate delta_;
  mutable std::mutex mutex_;
  mutable std::map<int, std::shared_ptr<const v1::MeshUpdate>> others_;
};

struct RelaySession {
  std::string id;
  v1::SessionInfo info;                             // state, times, versions
  std::shared_ptr<const v1::SessionStatus> status;  // null until the first status came
  std::shared_ptr<const v1::Topology> topology;     // shared between sessions with equal topology
  // The same without expression_basis (the rig, ~2.6 MB), made once per distinct topology:
  // what a stream that has already sent this topology's rig sends for a later session.
  std::shared_ptr<const v1::Topology> topology_without_rig;
  std::shared_ptr<const AvatarTopology> topology_decoded;
  std::shared_ptr<const RelayMesh> mesh;  // null before the first mesh
  std::map<std::string, std::shared_ptr<const v1::TextureChunk>>
      textures;  // whole textures, by material
  bool live() const { return info.state() == v1::LIVE || (status && status->state() == v1::LIVE); }
  bool finished() const { return status && status->state() != v1::LIVE; }
};
using RelaySessionPtr = std::shared_ptr<const RelaySession>;

// Newer session first in time: by start time, then id.
bool started_before(const RelaySession& a, const RelaySession& b);

class KioskMirror {
 public:
  using Subscriber = std::shared_ptr<service::LatestSlot<RelaySessionPtr>>;

  // Throws headcast::Error when the kiosk has no stream in NATS (never published) or
  // JetStream refuses the consumer.
  KioskMirror(natsConnection* nc, jsCtx* js, std::string kiosk, size_t keep_sessions = 32);
  ~KioskMirror();

  const std::string& kiosk() const { return kiosk_; }
  // Until the backlog (the last message of every subject) has arrived, up to timeout.
  bool wait_synced(std::chrono::milliseconds timeout);
  std::string auth() const;  // "sha256:<hex>", "none", or "" if the kiosk never said

  // A new slot starts with the kiosk's latest session, if it has one.
  Subscriber subscribe();
  void unsubscribe(const Subscriber& s);
  RelaySessionPtr find(const std::string& id) const;
  RelaySessionPtr latest() const;                 // by start time
  std::vector<RelaySessionPtr> sessions() const;  // oldest first
  size_t subscribers() const;
  uint64_t versions_skipped() const { return skipped_.load(); }

  // After NATS came back: a new consumer from the last message of every subject (a
  // restarted server may have forgotten ours). Repeated messages change nothing.
  void resubscribe();
  void close();  // ends every subscriber (relay shutdown)

 private:
  static void on_message(natsConnection*, natsSubscription*, natsMsg* msg, void* self);
  // cnats: a subscription's message handler may still run once after it was unsubscribed;
  // this callback comes after its last one has returned.
  static void on_complete(void* self);
  void handle(natsMsg* msg);
  void subscribe_stream();
  void publish_locked(const RelaySessionPtr& s);

  natsConnection* nc_;
  jsCtx* js_;
  const std::string kiosk_;
  const size_t keep_;
  mutable std::mutex mutex_;
  std::condition_variable synced_cv_;
  bool synced_ = false, closed_ = false;
  uint64_t sync_seq_ = 0;  // the stream's last sequence when we subscribed: synced once it arrived
  std::string auth_;
  std::map<std::string, RelaySessionPtr> sessions_;
  std::list<Subscriber> subscribers_;
  std::string last_topology_bytes_;
  std::shared_ptr<const v1::Topology> last_topology_;
  std::shared_ptr<const v1::Topology> last_topology_without_rig_;
  std::shared_ptr<const AvatarTopology> last_topology_decoded_;
  std::mutex sub_mutex_;  // guards sub_ against resubscribe() racing the destructor
  natsSubscription* sub_ = nullptr;
  // Subscriptions whose message handler may still run (their on_complete not yet come):
  // the destructor waits for none, so that no handler runs on a freed mirror.
  std::mutex live_mutex_;
  std::condition_variable live_cv_;
  int live_subscriptions_ = 0;
  std::atomic<uint64_t> skipped_{0};
};

}  // namespace headcast::relay
