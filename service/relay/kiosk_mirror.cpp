#include "service/relay/kiosk_mirror.h"

#include <algorithm>

#include "core/common/error.h"
#include "service/log.h"
#include "service/nats/fleet_subjects.h"
#include "service/nats/nats_connection.h"
#include "service/wire/avatar_messages.h"
#include "service/wire/position_codec.h"

namespace headcast::relay {
namespace {

wire::Encoding to_wire(v1::PositionEncoding e) {
  switch (e) {
    case v1::FLOAT32:
      return wire::Encoding::kFloat32;
    case v1::INT16:
      return wire::Encoding::kInt16;
    default:
      return wire::Encoding::kInt16Delta;
  }
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out(1);
  for (char c : s) {
    if (c == '.')
      out.emplace_back();
    else
      out.back() += c;
  }
  return out;
}

}  // namespace

std::vector<float> RelayMesh::positions(const AvatarTopology& topology) const {
  return wire::decode_positions(wire::positions_from_proto(delta_), topology.base_positions_m,
                                topology.num_positions());
}

std::shared_ptr<const v1::MeshUpdate> RelayMesh::in(v1::PositionEncoding encoding,
                                                    const AvatarTopology& topology) const {
  const wire::Encoding want = to_wire(encoding);
  if (want == wire::Encoding::kInt16Delta)
    return {std::shared_ptr<const v1::MeshUpdate>{}, &delta_};  // aliasing: no copy
  std::lock_guard<std::mutex> lock(mutex_);
  auto& slot = others_[static_cast<int>(want)];
  if (!slot) {
    auto m = std::make_shared<v1::MeshUpdate>();
    wire::fill_mesh(wire::encode_positions(positions(topology), topology.base_positions_m, want),
                    delta_.version(), delta_.ready_unix_us(), m.get());
    slot = std::move(m);
  }
  return slot;
}

bool started_before(const RelaySession& a, const RelaySession& b) {
  if (a.info.started_unix_ms() != b.info.started_unix_ms())
    return a.info.started_unix_ms() < b.info.started_unix_ms();
  return a.id < b.id;
}

KioskMirror::KioskMirror(natsConnection* nc, jsCtx* js, std::string kiosk, size_t keep_sessions)
    : nc_(nc), js_(js), kiosk_(std::move(kiosk)), keep_(keep_sessions) {
  subscribe_stream();
}

KioskMirror::~KioskMirror() {
  close();
  {
    std::lock_guard<std::mutex> lock(sub_mutex_);
    if (sub_) {
      natsSubscription_Unsubscribe(sub_);
      natsSubscription_Destroy(sub_);
    }
  }
  // A message handler still running (or about to, with a message already taken off the
  // queue) would use this mirror after it is freed: wait for every subscription's last one.
  // Bounded, so that a library that never calls back cannot hang the relay's shutdown.
  std::unique_lock<std::mutex> lock(live_mutex_);
  if (!live_cv_.wait_for(lock, std::chrono::seconds(10), [&] { return live_subscriptions_ == 0; }))
    HC_LOG_WARN("relay: kiosk '%s': a NATS message handler did not finish within 10 s", kiosk_.c_str());
}

void KioskMirror::on_complete(void* self) {
  auto* m = static_cast<KioskMirror*>(self);
  std::lock_guard<std::mutex> lock(m->live_mutex_);
  --m->live_subscriptions_;
  m->live_cv_.notify_all();
}

void KioskMirror::subscribe_stream() {
  const std::string stream = fleet::kiosk_stream(kiosk_);
  jsStreamInfo* si = nullptr;
  jsErrCode jerr = static_cast<jsErrCode>(0);
  natsStatus s = js_GetStreamInfo(&si, js_, stream.c_str(), nullptr, &jerr);
  if (s != NATS_OK) {
    if (jerr == JSStreamNotFoundErr || s == NATS_NOT_FOUND)
      throw Error("no kiosk '" + kiosk_ + "' in NATS (no stream " + stream + ")");
    throw Error(fleet::nats_error(s, ("reading stream " + stream).c_str()));
  }
  const bool empty = si->State.Msgs == 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    sync_seq_ = si->State.LastSeq;
  }
  jsStreamInfo_Destroy(si);

  jsSubOptions so;
  jsSubOptions_Init(&so);
  so.Stream = stream.c_str();
  so.Ordered = true;  // the library recreates it at the right sequence after a gap
  so.Config.DeliverPolicy = js_DeliverLastPerSubject;
  natsSubscription* sub = nullptr;
  s = js_Subscribe(&sub, js_, fleet::kiosk_subjects(kiosk_).c_str(), &KioskMirror::on_message, this,
                   nullptr, &so, &jerr);
  if (s != NATS_OK) throw Error(fleet::nats_error(s, ("following stream " + stream).c_str()));
  {
    std::lock_guard<std::mutex> lock(live_mutex_);
    if (natsSubscription_SetOnCompleteCB(sub, &KioskMirror::on_complete, this) == NATS_OK)
      ++live_subscriptions_;
  }
  // The backlog of a busy kiosk is tens of MB (topology and textures of every kept
  // session): room for it, so the library never drops messages as a slow consumer.
  natsSubscription_SetPendingLimits(sub, 1 << 20, 1 << 30);
  natsSubscription* old = nullptr;
  {
    std::lock_guard<std::mutex> lock(sub_mutex_);
    old = sub_;
    sub_ = sub;
  }
  if (old) {
    natsSubscription_Unsubscribe(old);
    natsSubscription_Destroy(old);
  }
  if (empty) {
    std::lock_guard<std::mutex> lock(mutex_);
    synced_ = true;
    synced_cv_.notify_all();
  }
}

void KioskMirror::resubscribe() {
  try {
    subscribe_stream();
    HC_LOG_INFO("relay: following kiosk '%s' again", kiosk_.c_str());
  } catch (const Error& e) {
    HC_LOG_WARN("relay: kiosk '%s': %s", kiosk_.c_str(), e.what());
  }
}

void KioskMirror::on_message(natsConnection*, natsSubscription*, natsMsg* msg, void* self) {
  try {
    static_cast<KioskMirror*>(self)->handle(msg);
  } catch (const std::exception& e) {
    // A bad message must not take the relay down: it is logged and left out.
    HC_LOG_WARN("relay: message on %s left out: %s", natsMsg_GetSubject(msg), e.what());
  }
  natsMsg_Destroy(msg);
}

void KioskMirror::handle(natsMsg* msg) {
  bool caught_up = false;
  jsMsgMetaData* meta = nullptr;
  if (natsMsg_GetMetaData(&meta, msg) == NATS_OK) {
    // Caught up with the state as it was when we subscribed: a busy kiosk keeps adding
    // messages, so "nothing pending" may never be seen.
    std::lock_guard<std::mutex> lock(mutex_);
    caught_up = meta->NumPending == 0 || meta->Sequence.Stream >= sync_seq_;
    jsMsgMetaData_Destroy(meta);
  }
  struct SyncOnExit {
    KioskMirror& m;
    bool caught_up;
    ~SyncOnExit() {
      if (!caught_up) return;
      std::lock_guard<std::mutex> lock(m.mutex_);
      m.synced_ = true;
      m.synced_cv_.notify_all();
    }
  } sync_on_exit{*this, caught_up};

  const std::vector<std::string> t = split(natsMsg_GetSubject(msg));
  const std::string data(natsMsg_GetData(msg), natsMsg_GetDataLength(msg));
  if (t.size() == 3 && t[2] == "auth") {
    std::lock_guard<std::mutex> lock(mutex_);
    auth_ = data;
    return;
  }
  if (t.size() < 4) return;
  const std::string& id = t[2];
  const std::string& what = t[3];
  if (what == "pose") return;  // the relay does not serve WatchPose

  // Parse outside the lock: a topology is ~1 MB.
  v1::AvatarUpdate u;
  v1::SessionInfo info;
  if (what == "info") {
    if (!info.ParseFromString(data)) throw Error("not a SessionInfo");
  } else if (!u.ParseFromString(data)) {
    throw Error("not an AvatarUpdate");
  }
  std::shared_ptr<const v1::Topology> topology, topology_without_rig;
  std::shared_ptr<const AvatarTopology> topology_decoded;
  if (what == "topology") {
    std::string bytes = u.topology().SerializeAsString();
    std::lock_guard<std::mutex> lock(mutex_);
    if (bytes == last_topology_bytes_) {  // the same model: one copy for all sessions
      topology = last_topology_;
      topology_without_rig = last_topology_without_rig_;
      topology_decoded = last_topology_decoded_;
    }
    if (!topology) {
      auto decoded =
          std::make_shared<const AvatarTopology>(wire::topology_from_proto(u.topology()));
      auto without_rig = std::make_shared<v1::Topology>(u.topology());
      without_rig->clear_expression_basis();
      topology = last_topology_ =
          std::make_shared<const v1::Topology>(std::move(*u.mutable_topology()));
      topology_without_rig = last_topology_without_rig_ = std::move(without_rig);
      topology_decoded = last_topology_decoded_ = decoded;
      last_topology_bytes_ = std::move(bytes);
    }
  }

  std::lock_guard<std::mutex> lock(mutex_);
  auto it = sessions_.find(id);
  auto s = std::make_shared<RelaySession>(it != sessions_.end() ? *it->second : RelaySession{});
  s->id = id;
  if (it == sessions_.end()) s->info.set_session_id(id);
  if (what == "info") {
    s->info = std::move(info);
  } else if (what == "status") {
    s->status = std::make_shared<const v1::SessionStatus>(std::move(*u.mutable_status()));
  } else if (what == "topology") {
    s->topology = topology;
    s->topology_without_rig = topology_without_rig;
    s->topology_decoded = topology_decoded;
  } else if (what == "mesh") {
    if (s->mesh && s->mesh->version() >= u.mesh().version())
      return;  // a repeat (republished after an outage)
    s->mesh = std::make_shared<const RelayMesh>(std::move(*u.mutable_mesh()));
  } else if (what == "texture" && t.size() == 5) {
    auto& cur = s->textures[t[4]];
    if (cur && cur->version() >= u.texture().version()) return;
    cur = std::make_shared<const v1::TextureChunk>(std::move(*u.mutable_texture()));
  } else {
    return;
  }
  RelaySessionPtr view = s;
  sessions_[id] = view;
  // Bounded like the daemon's hub: the oldest finished sessions go.
  while (sessions_.size() > keep_ + 1) {
    auto oldest = sessions_.end();
    for (auto i = sessions_.begin(); i != sessions_.end(); ++i)
      if (!i->second->live() &&
          (oldest == sessions_.end() || started_before(*i->second, *oldest->second)))
        oldest = i;
    if (oldest == sessions_.end() || oldest->first == id) break;
    sessions_.erase(oldest);
  }
  publish_locked(view);
}

void KioskMirror::publish_locked(const RelaySessionPtr& s) {
  for (const Subscriber& sub : subscribers_)
    if (sub->put(s)) ++skipped_;
}

bool KioskMirror::wait_synced(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  return synced_cv_.wait_for(lock, timeout, [&] { return synced_ || closed_; }) && synced_;
}

std::string KioskMirror::auth() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return auth_;
}

KioskMirror::Subscriber KioskMirror::subscribe() {
  auto s = std::make_shared<service::LatestSlot<RelaySessionPtr>>();
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) {
    s->close();
    return s;
  }
  RelaySessionPtr newest;
  for (const auto& [id, v] : sessions_)
    if (!newest || started_before(*newest, *v)) newest = v;
  if (newest) s->put(newest);
  subscribers_.push_back(s);
  return s;
}

void KioskMirror::unsubscribe(const Subscriber& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  subscribers_.remove(s);
}

size_t KioskMirror::subscribers() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return subscribers_.size();
}

RelaySessionPtr KioskMirror::find(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = sessions_.find(id);
  return it == sessions_.end() ? nullptr : it->second;
}

RelaySessionPtr KioskMirror::latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  RelaySessionPtr newest;
  for (const auto& [id, v] : sessions_)
    if (!newest || started_before(*newest, *v)) newest = v;
  return newest;
}

std::vector<RelaySessionPtr> KioskMirror::sessions() const {
  std::vector<RelaySessionPtr> out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [id, v] : sessions_) out.push_back(v);
  }
  std::sort(out.begin(), out.end(), [](const RelaySessionPtr& a, const RelaySessionPtr& b) {
    return started_before(*a, *b);
  });
  return out;
}

void KioskMirror::close() {
  std::lock_guard<std::mutex> lock(mutex_);
  closed_ = true;
  for (const Subscriber& s : subscribers_) s->close();
  synced_cv_.notify_all();
}

}  // namespace headcast::relay
