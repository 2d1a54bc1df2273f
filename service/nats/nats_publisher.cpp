#include "service/nats/nats_publisher.h"

#include <openssl/sha.h>

#include <cstdio>

#include "core/common/error.h"
#include "service/log.h"
#include "service/nats/object_store.h"
#include "service/session_messages.h"
#include "service/wire/avatar_messages.h"

namespace headcast::service {
namespace {

constexpr std::chrono::milliseconds kPoll{
    50};  // pose cadence and how soon a reconnection is noticed

std::string token_digest(const std::string& token) {
  if (token.empty()) return "none";
  uint8_t sha[SHA256_DIGEST_LENGTH];
  SHA256(reinterpret_cast<const uint8_t*>(token.data()), token.size(), sha);
  std::string out = "sha256:";
  char hex[3];
  for (uint8_t b : sha) std::snprintf(hex, sizeof hex, "%02x", b), out += hex;
  return out;
}

}  // namespace


NatsPublisher::NatsPublisher(const PublishConfig& c, AvatarHub& hub, const FaceModel& model,
                             const AvatarTopology& topology, const std::string& token,
                             DaemonStats& stats)
    : config_(c), hub_(hub), model_(model), auth_(token_digest(token)), stats_(stats) {
  c.check();
  v1::AvatarUpdate t;
  wire::fill_topology(topology, t.mutable_topology());
  topology_bytes_ = t.SerializeAsString();
  nats_ = std::make_unique<fleet::NatsConnection>(c.nats, [this](bool up) {
    stats_.nats_connected = up;
    if (up)
      resync_ = true;  // the run thread republishes everything
    else
      ++stats_.nats_outages;
  });
  stats_.nats_connected = nats_->connected();
  stats_.nats_outages = nats_->outages();
  doorbell_ = hub_.subscribe();
  poses_ = hub_.watch_pose();
  thread_ = std::thread([this] { run(); });
  HC_LOG_INFO("publishing kiosk '%s' to %s (stream %s%s%s)", c.kiosk.c_str(), c.nats.url.c_str(),
              fleet::kiosk_stream(c.kiosk).c_str(), c.glb_bucket.empty() ? "" : ", GLBs in bucket ",
              c.glb_bucket.c_str());
}

NatsPublisher::~NatsPublisher() { stop(); }

void NatsPublisher::stop() {
  if (stopping_.exchange(true)) return;
  if (thread_.joinable()) thread_.join();
  hub_.unsubscribe(doorbell_);
  hub_.unwatch_pose(poses_);
  nats_.reset();
}

void NatsPublisher::run() {
  bool dirty = true;  // sessions may have changed that NATS has not got
  while (true) {
    const bool last_round = stopping_.load();
    std::optional<SessionPtr> rang = doorbell_->take(kPoll);
    if (rang || last_round) dirty = true;
    if (doorbell_->closed() && !last_round)
      std::this_thread::sleep_for(kPoll);  // the hub shut down first
    // Poses at most 5 a second: every one is stored and goes to every relay following us.
    if (std::optional<PoseSample> p = poses_->take(std::chrono::milliseconds(0));
        p && nats_->connected()) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_pose_ >= std::chrono::milliseconds(200)) publish_pose(*p), last_pose_ = now;
    }
    if (nats_->connected() && resync_.exchange(false)) {
      // (Re)connected: the server may have lost everything (a new store); send it all.
      sent_.clear();
      dirty = true;
      if (!ensure_stream() || !publish(fleet::auth_subject(config_.kiosk), auth_)) {
        resync_ = true;
      } else if (counters_.messages > 0) {
        ++counters_.republished;
      }
    }
    if (dirty && nats_->connected() && !resync_) {
      bool ok = true;
      std::map<std::string, Sent> kept;
      for (const SessionPtr& s : hub_.sessions()) {
        Sent& sent = kept[s->id] = sent_[s->id];
        if (ok) ok = publish_session(*s, sent);
      }
      sent_.swap(kept);  // sessions the hub dropped are forgotten (the stream expires them)
      dirty = !ok;
      if (!ok)
        std::this_thread::sleep_for(
            std::chrono::milliseconds(200));  // NATS is struggling: back off a little
    }
    if (last_round) break;
  }
}

bool NatsPublisher::ensure_stream() {
  jsStreamInfo* si = nullptr;
  jsErrCode jerr = static_cast<jsErrCode>(0);
  const std::string name = fleet::kiosk_stream(config_.kiosk),
                    subjects = fleet::kiosk_subjects(config_.kiosk);
  if (js_GetStreamInfo(&si, nats_->js(), name.c_str(), nullptr, &jerr) == NATS_OK) {
    jsStreamInfo_Destroy(si);
  } else {
    const char* subj[] = {subjects.c_str()};
    jsStreamConfig sc;
    jsStreamConfig_Init(&sc);
    sc.Name = name.c_str();
    sc.Subjects = subj;
    sc.SubjectsLen = 1;
    sc.Storage = js_FileStorage;
    sc.MaxMsgsPerSubject = 1;  // latest-wins: the current state, nothing older
    sc.MaxAge = config_.state_max_age_s * 1000000000LL;
    sc.Discard = js_DiscardOld;
    sc.AllowDirect = true;
    const natsStatus s = js_AddStream(&si, nats_->js(), &sc, nullptr, &jerr);
    jsStreamInfo_Destroy(si);
    if (s != NATS_OK && jerr != JSStreamNameExistErr) {
      HC_LOG_WARN("%s", fleet::nats_error(s, ("creating stream " + name).c_str()).c_str());
      return false;
    }
  }
  if (!config_.glb_bucket.empty()) {
    try {
      fleet::ObjectStore(nats_->js(), config_.glb_bucket, config_.glb_ttl_s).ensure_stream();
    } catch (const Error& e) {
      HC_LOG_WARN("%s", e.what());
      return false;
    }
  }
  return true;
}

bool NatsPublisher::publish(const std::string& subject, const std::string& payload) {
  const int64_t max = natsConnection_GetMaxPayload(nats_->get());
  if (max > 0 && static_cast<int64_t>(payload.size()) > max) {
    // Retrying cannot help: say what to change, count it, and go on with the rest.
    ++counters_.failures;
    HC_LOG_ERROR(
        "NATS: %s is %zu bytes, over the server's max_payload of %lld: raise max_payload "
        "(docs/DEPLOYMENT.md)",
        subject.c_str(), payload.size(), static_cast<long long>(max));
    return true;
  }
  jsPubOptions po;
  jsPubOptions_Init(&po);
  po.MaxWait = 2000;
  jsPubAck* ack = nullptr;
  jsErrCode jerr = static_cast<jsErrCode>(0);
  const natsStatus s = js_Publish(&ack, nats_->js(), subject.c_str(), payload.data(),
                                  static_cast<int>(payload.size()), &po, &jerr);
  jsPubAck_Destroy(ack);
  if (s != NATS_OK) {
    ++counters_.failures;
    HC_LOG_WARN("%s", fleet::nats_error(s, ("publishing " + subject).c_str()).c_str());
    return false;
  }
  ++counters_.messages;
  counters_.bytes += payload.size();
  return true;
}

void NatsPublisher::publish_pose(const PoseSample& p) {
  if (p.session_id.empty()) return;
  v1::Pose msg;
  fill_pose(p, &msg);
  const std::string bytes = msg.SerializeAsString();
  // Fire and forget: poses come 10-30 times a second and only the newest one matters.
  natsConnection_Publish(nats_->get(),
                         fleet::session_subject(config_.kiosk, p.session_id, "pose").c_str(),
                         bytes.data(), static_cast<int>(bytes.size()));
}

bool NatsPublisher::publish_session(const SessionView& view, Sent& sent) {
  const auto subject = [&](const std::string& what) {
    return fleet::session_subject(config_.kiosk, view.id, what);
  };
  if (!fleet::is_subject_token(view.id)) return true;  // never happens with the daemon's ids
  const bool final = view.state != SessionState::kLive;
  // The finished rig first: whoever sees the FINISHED status can fetch it at once.
  if (final && view.version && !sent.glb && !config_.glb_bucket.empty()) {
    try {
      fleet::ObjectStore store(nats_->js(), config_.glb_bucket, config_.glb_ttl_s);
      store.put(fleet::glb_object_name(config_.kiosk, view.id), *view.version->glb(model_));
      ++counters_.glbs_stored;
      HC_LOG_INFO("stored %s in NATS bucket %s",
                  fleet::glb_object_name(config_.kiosk, view.id).c_str(),
                  config_.glb_bucket.c_str());
    } catch (const Error& e) {
      ++counters_.failures;
      HC_LOG_WARN("%s", e.what());
      return false;
    }
    sent.glb = true;
  }
  v1::SessionInfo info;
  fill_info(view, &info);
  if (std::string bytes = info.SerializeAsString(); bytes != sent.info) {
    if (!publish(subject("info"), bytes)) return false;
    sent.info = std::move(bytes);
  }
  if (!sent.topology) {
    v1::AvatarUpdate id;
    id.set_session_id(view.id);
    // topology_bytes_ + the id: protobuf merges concatenated messages, so the 950 KB
    // topology is serialized once per daemon, not once per session.
    if (!publish(subject("topology"), topology_bytes_ + id.SerializeAsString())) return false;
    sent.topology = true;
  }
  if (view.version) {
    const PublishedVersion& pv = *view.version;
    const AvatarVersion& av = pv.avatar();
    if (av.mesh_version != sent.mesh_version) {
      v1::AvatarUpdate u;
      u.set_session_id(view.id);
      wire::fill_mesh(pv.encoded(wire::Encoding::kInt16Delta), av.mesh_version, pv.ready_unix_us(),
                      u.mutable_mesh());
      if (!publish(subject("mesh"), u.SerializeAsString())) return false;
      sent.mesh_version = av.mesh_version;
    }
    if (av.textures && av.texture_version != sent.texture_version) {
      for (const MaterialTexture& t : *av.textures) {
        v1::AvatarUpdate u;
        u.set_session_id(view.id);
        v1::TextureChunk* c = u.mutable_texture();
        c->set_version(av.texture_version);
        c->set_material(t.material);
        c->set_mime(t.texture.mime);
        c->set_total_size(t.texture.bytes.size());
        c->set_offset(0);
        c->set_data(t.texture.bytes.data(), t.texture.bytes.size());
        c->set_last(true);
        if (!fleet::is_subject_token(t.material)) continue;
        if (!publish(subject("texture." + t.material), u.SerializeAsString())) return false;
      }
      sent.texture_version = av.texture_version;
    }
  }
  // The status last: a relay that sees FINISHED has the final mesh and textures already.
  v1::AvatarUpdate st;
  st.set_session_id(view.id);
  fill_status(view, st.mutable_status());
  if (std::string bytes = st.SerializeAsString(); bytes != sent.status) {
    if (!publish(subject("status"), bytes)) return false;
    sent.status = std::move(bytes);
  }
  return true;
}

}  // namespace headcast::service
