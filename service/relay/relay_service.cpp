#include "service/relay/relay_service.h"

#include <openssl/sha.h>

#include <chrono>
#include <cstdio>
#include <set>
#include <thread>

#include "core/common/error.h"
#include "core/io/glb_writer.h"
#include "service/log.h"
#include "service/same_secret.h"
#include "service/nats/fleet_subjects.h"
#include "service/nats/object_store.h"
#include "service/wire/avatar_messages.h"
#include "service/wire/chunked_messages.h"

namespace headcast::relay {
namespace {

constexpr std::chrono::milliseconds kWake{
    200};                                // how often a waiting stream checks for cancellation
constexpr size_t kKeepGlbs = 8;
constexpr std::chrono::seconds kFinishWait{
    10};  // longest wait for a session's final version before the next

int64_t unix_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string sha256_hex(const std::string& s) {
  uint8_t sha[SHA256_DIGEST_LENGTH];
  SHA256(reinterpret_cast<const uint8_t*>(s.data()), s.size(), sha);
  std::string out;
  char hex[3];
  for (uint8_t b : sha) std::snprintf(hex, sizeof hex, "%02x", b), out += hex;
  return out;
}

grpc::Status shutting_down() { return {grpc::StatusCode::UNAVAILABLE, "relay is shutting down"}; }

// Writes a kiosk's sessions to one subscriber in the daemon's order: a new session's status
// and topology, then the newest mesh and textures, then the status (so a FINISHED status
// always comes after the final mesh and textures).
class RelayStream {
 public:
  RelayStream(grpc::ServerWriter<v1::AvatarUpdate>* w, v1::PositionEncoding e, bool skip_texture,
              RelayCounters& c)
      : writer_(w),
        encoding_(e),
        skip_texture_(skip_texture),
        counters_(c),
        subscribed_us_(unix_us()) {}

  const std::string& session() const { return session_; }
  const RelaySession& current() const { return current_; }  // id and info of the session being sent

  bool send(const RelaySession& v) {
    if (v.id != session_) {
      // Following the kiosk: a repeated message of an older session changes nothing here.
      if (!session_.empty() && started_before(v, current_)) return true;
      session_ = v.id;
      current_ = RelaySession{};
      current_.id = v.id;
      current_.info = v.info;
      topology_sent_ = false;
      mesh_version_ = 0;
      texture_versions_.clear();
      status_.clear();
      if (v.status && !write_status(v)) return false;
    }
    if (!topology_sent_) {
      if (!v.topology) return true;  // nothing can be drawn before it
      v1::AvatarUpdate u;
      u.set_session_id(v.id);
      // The rig goes in the first Topology of a stream only, as the daemon sends it
      // (headcast.proto, Topology.expression_basis): a later session of the same model gets
      // the topology without its 2.6 MB, and the client keeps the rig it has.
      const bool rig_sent = rig_sent_for_ == v.topology && v.topology_without_rig;
      *u.mutable_topology() = rig_sent ? *v.topology_without_rig : *v.topology;
      if (!write(u)) return false;
      topology_sent_ = true;
      if (v.topology->has_expression_basis()) rig_sent_for_ = v.topology;
    }
    if (v.mesh && v.mesh->version() > mesh_version_ && v.topology_decoded) {
      v1::AvatarUpdate u;
      u.set_session_id(v.id);
      *u.mutable_mesh() = *v.mesh->in(encoding_, *v.topology_decoded);
      if (!write(u)) return false;
      if (v.mesh->ready_unix_us() >= subscribed_us_)
        counters_.latency_ms.add((unix_us() - v.mesh->ready_unix_us()) / 1e3);
      mesh_version_ = v.mesh->version();
    }
    if (!skip_texture_ && mesh_version_ > 0)
      for (const auto& [material, t] : v.textures)
        if (t->version() > texture_versions_[material]) {
          if (!write_texture(v.id, *t)) return false;
          texture_versions_[material] = t->version();
        }
    return !v.status || write_status(v);
  }

 private:
  bool write_status(const RelaySession& v) {
    std::string bytes = v.status->SerializeAsString();
    if (bytes == status_) return true;
    v1::AvatarUpdate u;
    u.set_session_id(v.id);
    *u.mutable_status() = *v.status;
    if (!write(u)) return false;
    status_ = std::move(bytes);
    return true;
  }

  bool write_texture(const std::string& session, const v1::TextureChunk& whole) {
    const std::string& bytes = whole.data();
    return wire::write_texture_chunks(session, whole.version(), whole.material(), whole.mime(), bytes.data(),
                                      bytes.size(), wire::kChunkBytes,
                                      [this](const v1::AvatarUpdate& u) { return write(u); });
  }

  bool write(const v1::AvatarUpdate& u) {
    if (!writer_->Write(u)) return false;
    ++counters_.updates_sent;
    return true;
  }

  grpc::ServerWriter<v1::AvatarUpdate>* writer_;
  v1::PositionEncoding encoding_;
  bool skip_texture_;
  RelayCounters& counters_;
  int64_t subscribed_us_;
  std::string session_;
  RelaySession current_;
  bool topology_sent_ = false;
  std::shared_ptr<const v1::Topology> rig_sent_for_;  // the topology whose rig this stream sent
  uint64_t mesh_version_ = 0;
  std::map<std::string, uint64_t> texture_versions_;
  std::string status_;
};

}  // namespace

RelayService::RelayService(fleet::NatsConnection& nats, std::string glb_bucket)
    : nats_(nats), glb_bucket_(std::move(glb_bucket)) {}

RelayService::~RelayService() { shutdown(); }

grpc::Status RelayService::open(const grpc::ServerContext* ctx, const std::string& kiosk,
                                std::shared_ptr<KioskMirror>& out) {
  if (shut_down_) return shutting_down();
  if (kiosk.empty())
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "a relay serves many kiosks: name one in the request's kiosk field (headcast watch "
            "--kiosk NAME)"};
  if (!fleet::is_subject_token(kiosk))
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "kiosk name '" + kiosk + "': letters, digits, - and _ only"};
  if (!nats_.connected()) return {grpc::StatusCode::UNAVAILABLE, "relay: not connected to NATS"};
  {
    std::lock_guard<std::mutex> lock(mirrors_mutex_);
    auto it = mirrors_.find(kiosk);
    if (it == mirrors_.end()) {
      try {
        it = mirrors_.emplace(kiosk, std::make_shared<KioskMirror>(nats_.get(), nats_.js(), kiosk))
                 .first;
        HC_LOG_INFO("relay: following kiosk '%s'", kiosk.c_str());
      } catch (const Error& e) {
        return {grpc::StatusCode::NOT_FOUND, e.what()};
      }
    }
    out = it->second;
  }
  if (!out->wait_synced(std::chrono::seconds(5)))
    return {grpc::StatusCode::UNAVAILABLE, "relay: still reading kiosk '" + kiosk + "' from NATS"};
  // The kiosk's own token, as the kiosk itself would check it.
  const std::string policy = out->auth();
  if (policy == "none") return grpc::Status::OK;
  if (policy.rfind("sha256:", 0) != 0)
    return {grpc::StatusCode::PERMISSION_DENIED,
            "kiosk '" + kiosk + "' has not announced its token policy"};
  const auto& md = ctx->client_metadata();
  auto it = md.find("authorization");
  if (it == md.end())
    return {grpc::StatusCode::UNAUTHENTICATED,
            "kiosk '" + kiosk + "' needs 'authorization: Bearer <token>' metadata"};
  const std::string value(it->second.data(), it->second.size());
  if (value.rfind("Bearer ", 0) != 0 || !service::same_secret(sha256_hex(value.substr(7)), policy.substr(7)))
    return {grpc::StatusCode::UNAUTHENTICATED, "wrong token for kiosk '" + kiosk + "'"};
  return grpc::Status::OK;
}

grpc::Status RelayService::Subscribe(grpc::ServerContext* ctx, const v1::SubscribeRequest* req,
                                     grpc::ServerWriter<v1::AvatarUpdate>* writer) {
  std::shared_ptr<KioskMirror> mirror;
  if (grpc::Status s = open(ctx, req->kiosk(), mirror); !s.ok()) return s;
  switch (req->encoding()) {
    case v1::POSITION_ENCODING_UNSPECIFIED:
    case v1::FLOAT32:
    case v1::INT16:
    case v1::INT16_DELTA:
      break;
    default:
      return {grpc::StatusCode::INVALID_ARGUMENT, "unknown position encoding"};
  }
  const std::string& wanted = req->session_id();
  if (!wanted.empty() && !mirror->find(wanted))
    return {grpc::StatusCode::NOT_FOUND,
            "kiosk '" + req->kiosk() + "' has no session '" + wanted + "'"};
  KioskMirror::Subscriber slot = mirror->subscribe();
  ++counters_.subscribers;
  struct Leave {
    KioskMirror& m;
    const KioskMirror::Subscriber& slot;
    RelayCounters& c;
    ~Leave() {
      m.unsubscribe(slot);
      --c.subscribers;
    }
  } leave{*mirror, slot, counters_};
  HC_LOG_DEBUG("relay: subscriber %s joined kiosk '%s'", ctx->peer().c_str(), req->kiosk().c_str());
  RelayStream stream(writer, req->encoding(), req->skip_texture(), counters_);
  if (!wanted.empty()) {
    while (!ctx->IsCancelled()) {
      std::optional<RelaySessionPtr> woke = slot->take(kWake);
      if (slot->closed()) return shutting_down();
      if (!woke) continue;
      const RelaySessionPtr view = mirror->find(wanted);
      if (!view) return {grpc::StatusCode::NOT_FOUND, "session '" + wanted + "' was dropped"};
      if (!stream.send(*view)) return {grpc::StatusCode::CANCELLED, "client went away"};
      if (view->finished()) return grpc::Status::OK;
    }
    return {grpc::StatusCode::CANCELLED, "cancelled"};
  }
  // Following the kiosk: the newest session at joining, then every later one in the order
  // they started, each until its final state was sent. The next person's session can start
  // before the last one's final version is out (the kiosk finishes it in the background),
  // so a stream stays with a session until it finished (or kFinishWait passed while a newer
  // one waits): no client misses a final version, nor a session that began after it joined.
  std::set<std::string> before_join;
  for (const RelaySessionPtr& s : mirror->sessions()) before_join.insert(s->id);
  const bool had_session = !before_join.empty();
  auto newer_waiting_since = std::chrono::steady_clock::now();
  bool newer_waiting = false;
  while (!ctx->IsCancelled()) {
    std::optional<RelaySessionPtr> woke = slot->take(kWake);
    if (slot->closed()) return shutting_down();
    RelaySessionPtr current;
    if (stream.session().empty()) {
      if (had_session) {
        current = woke ? *woke : nullptr;  // the slot's first value: the newest at joining
      } else {
        for (const RelaySessionPtr& s : mirror->sessions())
          if (!before_join.count(s->id)) {  // the first one that began after we joined
            current = s;
            break;
          }
      }
      if (!current) continue;
    } else {
      current = mirror->find(stream.session());
    }
    if (current && !stream.send(*current)) return {grpc::StatusCode::CANCELLED, "client went away"};
    // The next session in start order, once this one is over.
    RelaySessionPtr next;
    for (const RelaySessionPtr& s : mirror->sessions())
      if (started_before(current ? *current : stream.current(), *s)) {
        next = s;
        break;
      }
    if (!next) {
      newer_waiting = false;
      continue;
    }
    if (!newer_waiting)
      newer_waiting = true, newer_waiting_since = std::chrono::steady_clock::now();
    const bool waited_enough =
        std::chrono::steady_clock::now() - newer_waiting_since >= kFinishWait;
    if (!current || current->finished() || waited_enough) {
      newer_waiting = false;
      if (!stream.send(*next)) return {grpc::StatusCode::CANCELLED, "client went away"};
    }
  }
  return {grpc::StatusCode::CANCELLED, "cancelled"};
}

std::shared_ptr<const std::vector<uint8_t>> RelayService::finished_glb(const std::string& kiosk,
                                                                       const std::string& session) {
  const std::string name = fleet::glb_object_name(kiosk, session);
  std::lock_guard<std::mutex> lock(
      glb_mutex_);  // one fetch at a time: the others then find it here
  if (auto it = glbs_.find(name); it != glbs_.end()) return it->second;
  if (glb_bucket_.empty()) return nullptr;
  fleet::ObjectStore store(nats_.js(), glb_bucket_, 1);
  std::optional<std::vector<uint8_t>> bytes = store.get(name);
  if (!bytes) return nullptr;
  auto glb = std::make_shared<const std::vector<uint8_t>>(std::move(*bytes));
  if (glbs_.size() >= kKeepGlbs) glbs_.erase(glbs_.begin());
  glbs_[name] = glb;
  return glb;
}

grpc::Status RelayService::GetAvatar(grpc::ServerContext* ctx, const v1::GetAvatarRequest* req,
                                     grpc::ServerWriter<v1::AvatarChunk>* writer) {
  std::shared_ptr<KioskMirror> mirror;
  if (grpc::Status s = open(ctx, req->kiosk(), mirror); !s.ok()) return s;
  RelaySessionPtr view;
  if (req->session_id().empty()) {
    for (const RelaySessionPtr& s : mirror->sessions())
      if (s->mesh && s->info.state() != v1::DISCARDED) view = s;
  } else {
    view = mirror->find(req->session_id());
  }
  if (!view || !view->mesh || !view->topology_decoded)
    return {grpc::StatusCode::NOT_FOUND, "no avatar yet"};
  std::shared_ptr<const std::vector<uint8_t>> glb;
  uint64_t texture_version = 0;
  for (const auto& [m, t] : view->textures)
    texture_version = std::max<uint64_t>(texture_version, t->version());
  if (view->finished()) {
    // The full rig (53 morph targets) from the object store; the kiosk stores it before
    // it announces FINISHED, so it is there (a few tries cover a store still in flight).
    try {
      for (int i = 0; i < 25 && !glb; ++i) {
        glb = finished_glb(req->kiosk(), view->id);
        if (!glb) std::this_thread::sleep_for(std::chrono::milliseconds(200));
      }
    } catch (const Error& e) {
      return {grpc::StatusCode::UNAVAILABLE, e.what()};
    }
    if (!glb)
      return {grpc::StatusCode::NOT_FOUND,
              "the finished avatar of '" + view->id + "' is not in the object store"};
  } else {
    // Live: the newest shape and textures as the stream carries them (no morph targets yet).
    AvatarTextures textures;
    for (const auto& [m, t] : view->textures)
      textures.push_back(
          MaterialTexture{m, ExportTexture{t->mime(), {t->data().begin(), t->data().end()}}});
    glb = std::make_shared<const std::vector<uint8_t>>(encode_glb(wire::export_mesh_from_wire(
        *view->topology_decoded, view->mesh->positions(*view->topology_decoded), textures)));
  }
  const bool sent = wire::send_in_chunks(glb->data(), glb->size(), wire::kChunkBytes,
                                         [&](size_t off, const char* piece, size_t n) {
                                           v1::AvatarChunk c;
                                           c.set_session_id(view->id);
                                           c.set_mesh_version(view->mesh->version());
                                           c.set_texture_version(texture_version);
                                           c.set_total_size(glb->size());
                                           c.set_offset(off);
                                           c.set_data(piece, n);
                                           return writer->Write(c);
                                         });
  if (!sent) return {grpc::StatusCode::CANCELLED, "client went away"};
  return grpc::Status::OK;
}

grpc::Status RelayService::ListSessions(grpc::ServerContext* ctx,
                                        const v1::ListSessionsRequest* req,
                                        v1::ListSessionsResponse* resp) {
  std::shared_ptr<KioskMirror> mirror;
  if (grpc::Status s = open(ctx, req->kiosk(), mirror); !s.ok()) return s;
  for (const RelaySessionPtr& s : mirror->sessions()) *resp->add_sessions() = s->info;
  return grpc::Status::OK;
}

grpc::Status RelayService::GetStats(grpc::ServerContext*, const v1::GetStatsRequest*,
                                    v1::Stats* r) {
  // The relay's own counters (no kiosk's data: no token needed).
  uint64_t skipped = 0;
  size_t kiosks = 0;
  {
    std::lock_guard<std::mutex> lock(mirrors_mutex_);
    for (const auto& [k, m] : mirrors_) skipped += m->versions_skipped(), ++kiosks;
  }
  r->set_subscribers(static_cast<uint32_t>(counters_.subscribers.load()));
  r->set_updates_sent(counters_.updates_sent);
  r->set_versions_skipped(skipped);
  r->set_update_latency_p50_ms(counters_.latency_ms.percentile(0.5));
  r->set_update_latency_p99_ms(counters_.latency_ms.percentile(0.99));
  r->set_nats_connected(nats_.connected());
  r->set_nats_outages(nats_.outages());
  r->set_source("relay for " + std::to_string(kiosks) + " kiosk(s) via " + nats_.url());
  return grpc::Status::OK;
}

void RelayService::resubscribe_all() {
  std::vector<std::shared_ptr<KioskMirror>> all;
  {
    std::lock_guard<std::mutex> lock(mirrors_mutex_);
    for (const auto& [k, m] : mirrors_) all.push_back(m);
  }
  for (const auto& m : all) m->resubscribe();
}

void RelayService::shutdown() {
  if (shut_down_.exchange(true)) return;
  std::lock_guard<std::mutex> lock(mirrors_mutex_);
  for (const auto& [k, m] : mirrors_) m->close();
}

}  // namespace headcast::relay
