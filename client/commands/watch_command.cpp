// headcast watch ADDR [--session ID] --out DIR: subscribes to a headcastd, rebuilds the
// avatar from the stream (topology once, then mesh and texture updates) and writes the
// newest one as DIR/<session>.glb on every update, atomically, so a viewer watching the
// file never reads half of one. Its 53 expression morph targets come from the topology's
// rig (Topology.expression_basis). When a session finishes, the daemon's own final GLB
// replaces it via GetAvatar (unless --no-rig).
//
// Several addresses (relays of a fleet, `headcast relay`): when the stream breaks, it
// subscribes to the next one and resumes at the latest version; versions older than those
// it has (a relay that lags) never replace the GLB it keeps.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "client/command_registry.h"
#include "client/commands/grpc_client.h"
#include "core/common/binary_io.h"
#include "core/common/error.h"
#include "core/io/glb_writer.h"
#include "headcast/v1/headcast.grpc.pb.h"
#include "service/wire/avatar_messages.h"
#include "service/wire/client_channel.h"
#include "service/wire/rig_messages.h"

namespace headcast::cli {
namespace {

namespace v1 = headcast::v1;

struct WatchOptions {
  std::vector<std::string> addresses;
  std::string kiosk;           // through a relay: which kiosk
  double reconnect_for_s = -1;  // <0: 30 s with several addresses, else 0 (no reconnection)
  std::string session, out, encoding = "int16-delta";
  wire::ClientOptions client;
  bool skip_texture = false, json = false, exit_when_finished = false, no_rig = false;
};

int64_t unix_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// One session as the stream has built it so far.
struct SessionMirror {
  std::string id;
  std::optional<AvatarTopology> topology;
  std::vector<ExportMorphTarget> morph_targets;  // the topology's rig, dense: made once
  std::vector<float> positions;
  uint64_t mesh_version = 0, texture_version = 0;
  std::map<std::string, MaterialTexture> textures;  // by material, the newest of each
  std::string texture_parts;  // chunks of the texture being received
  bool seen_live = false;     // a status while it was live came
  bool finished = false;      // its final status came
  bool skip = false;          // following the kiosk: it was over before we joined
  bool rig = false;           // the full rig was written: no more wire GLBs
};

class Watcher {
 public:
  explicit Watcher(const WatchOptions& o) : o_(o) {
    std::filesystem::create_directories(o.out);
    if (o_.reconnect_for_s < 0) o_.reconnect_for_s = o_.addresses.size() > 1 ? 30 : 0;
  }

  // Subscribes to the addresses in turn until the watch is over: a broken stream (the
  // server died or went away: UNAVAILABLE and the like) moves on to the next address for up
  // to --reconnect-for seconds; a refusal (wrong token, unknown session) ends it at once.
  void run() {
    connect(0);
    auto broken_since = std::chrono::steady_clock::now();
    while (true) {
      const size_t received = bytes_;
      // Following the kiosk, a broken stream resumes the session it was in (another server
      // would start at the kiosk's newest, and this one's final version would be lost).
      const std::string resume = o_.session.empty() && m_.seen_live && !m_.finished && !m_.skip ? m_.id : "";
      const grpc::Status s = subscribe_once(resume.empty() ? o_.session : resume);
      if (s.ok() && (done_ || resume.empty())) return;
      if (s.ok()) continue;  // the resumed session is over: follow the kiosk again
      if (!resume.empty() && s.error_code() == grpc::StatusCode::NOT_FOUND) {
        m_.skip = true;  // gone from the server: follow the kiosk
        continue;
      }
      if (bytes_ > received) broken_since = std::chrono::steady_clock::now();  // it was working
      if (!fail_over(s, broken_since)) throw Error(grpc_error(what("watch"), s, o_.client));
    }
  }

 private:
  void connect(size_t attempt) {
    attempt_ = attempt;
    stub_ = v1::Headcast::NewStub(wire::make_channel(address(), o_.client));
  }
  const std::string& address() const { return o_.addresses[attempt_ % o_.addresses.size()]; }
  std::string what(const char* call) const { return o_.addresses.size() > 1 ? call + (" " + address()) : call; }

  // After a failed call: moves to the next address and returns true, unless the server
  // refused (a wrong token, an unknown session: every server would) or the addresses
  // have been failing for --reconnect-for seconds.
  bool fail_over(const grpc::Status& s, std::chrono::steady_clock::time_point broken_since) {
    const grpc::StatusCode c = s.error_code();
    const bool refused = c == grpc::StatusCode::UNAUTHENTICATED || c == grpc::StatusCode::PERMISSION_DENIED ||
                         c == grpc::StatusCode::INVALID_ARGUMENT || c == grpc::StatusCode::NOT_FOUND ||
                         c == grpc::StatusCode::UNIMPLEMENTED;
    const double broken_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - broken_since).count();
    if (refused || broken_s >= o_.reconnect_for_s) return false;
    const std::string from = address();
    connect(attempt_ + 1);
    event("reconnect", {{"from", from}, {"to", address()}, {"reason", grpc_error("stream", s, o_.client)}});
    // The next address at once; after a full round that failed, a short pause.
    if (attempt_ % o_.addresses.size() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(250));
    return true;
  }

  // One subscription; OK when the watch is over.
  grpc::Status subscribe_once(const std::string& session) {
    v1::SubscribeRequest req;
    req.set_kiosk(o_.kiosk);
    req.set_session_id(session);
    req.set_skip_texture(o_.skip_texture);
    if (o_.encoding == "float32") req.set_encoding(v1::FLOAT32);
    else if (o_.encoding == "int16") req.set_encoding(v1::INT16);
    else req.set_encoding(v1::INT16_DELTA);
    ctx_ = wire::make_context(o_.client);
    subscribed_us_ = unix_us();
    stream_rig_.reset();  // a new stream (another server, perhaps) sends its own
    auto reader = stub_->Subscribe(ctx_.get(), req);
    v1::AvatarUpdate u;
    bool done = false;
    while (!done && reader->Read(&u)) {
      bytes_ += u.ByteSizeLong();
      done = handle(u);
    }
    if (done) ctx_->TryCancel();
    done_ = done;
    const grpc::Status s = reader->Finish();
    if (!done && !s.ok()) return s;
    // One session: the daemon sent its final state, then ended the stream.
    if (!o_.session.empty() && m_.finished && m_.mesh_version > 0 && !o_.no_rig && !m_.rig) fetch_rig();
    return grpc::Status::OK;
  }

  // True when the watch is over.
  bool handle(const v1::AvatarUpdate& u) {
    if (u.session_id() != m_.id) {
      m_ = SessionMirror{};
      m_.id = u.session_id();
    }
    if (m_.skip) return false;
    switch (u.kind_case()) {
      case v1::AvatarUpdate::kTopology:
        m_.topology = wire::topology_from_proto(u.topology());
        // A stream sends the rig with its first Topology only (it is the same for every
        // session): later sessions keep the one it brought.
        if (m_.topology->rig.empty() && stream_rig_) m_.topology->rig = *stream_rig_;
        if (!m_.topology->rig.empty() && !stream_rig_) stream_rig_ = m_.topology->rig;
        m_.morph_targets = wire::rig_morph_targets(*m_.topology);
        if (m_.mesh_version == 0) m_.positions = m_.topology->base_positions_m;  // else: a new stream, same session
        event("topology",
              {{"positions", m_.topology->num_positions()}, {"bytes", u.ByteSizeLong()}});
        return false;
      case v1::AvatarUpdate::kMesh: {
        if (!m_.topology) throw Error("watch: a mesh update came before the topology");
        if (u.mesh().version() <= m_.mesh_version) return false;  // one we have (a resumed stream)
        m_.positions = wire::decode_positions(wire::positions_from_proto(u.mesh()), m_.topology->base_positions_m,
                                              m_.topology->num_positions());
        m_.mesh_version = u.mesh().version();
        write_glb_file();
        // latency_ms: this version was made ready on the daemon -> received here. A
        // version that was ready before we subscribed (the current state, sent first to a
        // late subscriber) measures how old it is, not the delivery: it is age_ms instead.
        const double ms = std::round((unix_us() - u.mesh().ready_unix_us()) / 10.0) / 100.0;
        const bool catch_up = u.mesh().ready_unix_us() < subscribed_us_;
        event("mesh", {{"version", m_.mesh_version},
                       {"bytes", u.ByteSizeLong()},
                       {catch_up ? "age_ms" : "latency_ms", ms}});
        return false;
      }
      case v1::AvatarUpdate::kTexture: {
        const v1::TextureChunk& c = u.texture();
        if (c.offset() == 0) m_.texture_parts.clear();
        m_.texture_parts += c.data();
        if (!c.last()) return false;
        if (m_.texture_parts.size() != c.total_size()) throw Error("watch: a texture arrived incomplete");
        if (c.version() < m_.texture_version) return false;  // older than ours (a lagging relay)
        m_.textures[c.material()] =
            MaterialTexture{c.material(), ExportTexture{c.mime(), {m_.texture_parts.begin(), m_.texture_parts.end()}}};
        m_.texture_version = c.version();
        if (m_.mesh_version > 0) write_glb_file();
        event("texture",
              {{"version", c.version()}, {"material", c.material()}, {"bytes", c.total_size()}});
        return false;
      }
      case v1::AvatarUpdate::kStatus: return on_status(u.status());
      default: return false;
    }
  }

  bool on_status(const v1::SessionStatus& s) {
    nlohmann::ordered_json slots = nlohmann::ordered_json::array();
    for (const v1::SlotStatus& slot : s.slots())
      if (slot.filled()) slots.push_back(v1::Slot_Name(slot.slot()));
    const bool finished = s.state() == v1::FINISHED || s.state() == v1::DISCARDED;
    if (s.state() == v1::LIVE) m_.seen_live = true;
    if (finished && !m_.seen_live && o_.session.empty()) {
      // Following the kiosk and this person had already left: wait for the next one.
      m_.skip = true;
      return false;
    }
    m_.finished = finished;
    event("status", {{"state", v1::SessionState_Name(s.state())},
                     {"slots", slots},
                     {"mesh_version", s.mesh_version()},
                     {"message", s.message()}});
    if (!o_.session.empty()) return false;  // the daemon ends the stream after the final state
    if (s.state() == v1::FINISHED && s.mesh_version() > 0 && !o_.no_rig && !m_.rig) fetch_rig();
    return finished && o_.exit_when_finished;
  }

  void write_glb_file() {
    if (m_.rig) return;
    AvatarTextures textures;
    for (const auto& [material, t] : m_.textures) textures.push_back(t);
    const ExportMesh mesh = wire::export_mesh_from_wire(*m_.topology, m_.positions, textures, m_.morph_targets);
    const std::vector<uint8_t> glb = encode_glb(mesh);
    write_file_atomic(path(), glb.data(), glb.size());
  }

  // The finished avatar with its morph targets, as headcastd's GetAvatar serves it.
  void fetch_rig() {
    v1::GetAvatarRequest req;
    req.set_kiosk(o_.kiosk);
    req.set_session_id(m_.id);
    std::string glb;
    const auto broken_since = std::chrono::steady_clock::now();
    while (true) {
      auto ctx = wire::make_context(o_.client);
      auto reader = stub_->GetAvatar(ctx.get(), req);
      glb.clear();
      v1::AvatarChunk c;
      while (reader->Read(&c)) glb += c.data();
      const grpc::Status s = reader->Finish();
      if (s.ok()) break;
      if (!fail_over(s, broken_since)) throw Error(grpc_error(what("watch: GetAvatar"), s, o_.client));
    }
    write_file_atomic(path(), glb.data(), glb.size());
    m_.rig = true;
    event("avatar", {{"bytes", glb.size()}, {"path", path()}});
  }

  std::string path() const { return (std::filesystem::path(o_.out) / (m_.id + ".glb")).string(); }

  // --json: one complete JSON object per line; otherwise one readable line per event.
  void event(const char* kind, const nlohmann::ordered_json& fields) {
    if (o_.json) {
      nlohmann::ordered_json j = {{"event", kind}, {"session", m_.id}};
      for (const auto& [key, value] : fields.items()) j[key] = value;
      j["total_bytes"] = bytes_;
      std::printf("%s\n",
                  j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace).c_str());
    } else {
      std::string text;
      for (const auto& [key, value] : fields.items()) {
        std::string v = value.is_string() ? value.get<std::string>() : value.dump();
        if (value.is_string() && v.find(' ') != std::string::npos) v = "\"" + v + "\"";
        if (key == "slots") {
          v.clear();
          for (const auto& slot : value) v += (v.empty() ? "" : ",") + slot.get<std::string>();
          if (v.empty()) v = "none";
        }
        text += (text.empty() ? "" : "  ") + key + " " + v;
      }
      std::printf("[%s] %-8s %s  (received %.1f KB)\n", m_.id.c_str(), kind, text.c_str(),
                  bytes_ / 1024.0);
    }
    std::fflush(stdout);
  }

  WatchOptions o_;
  std::unique_ptr<v1::Headcast::Stub> stub_;
  size_t attempt_ = 0;  // the address in use: addresses[attempt_ % size]
  bool done_ = false;   // the watch is over (--exit-when-finished)
  std::unique_ptr<grpc::ClientContext> ctx_;
  SessionMirror m_;
  std::optional<ExpressionRig> stream_rig_;  // the rig this subscription brought
  size_t bytes_ = 0;
  int64_t subscribed_us_ = 0;
};

CommandRegistrar registrar([](CLI::App& app) {
  auto o = std::make_shared<WatchOptions>();
  auto* cmd = app.add_subcommand("watch", "Receive a headcastd's avatar live and keep the newest GLB in a folder");
  cmd->add_option("address", o->addresses, "headcastd or relay address(es), host:port; several: fail over in turn")
      ->required();
  cmd->add_option("--kiosk", o->kiosk, "Through a relay: the kiosk to watch (its headcastd --kiosk)");
  cmd->add_option("--reconnect-for", o->reconnect_for_s,
                  "Seconds to keep trying the addresses after a stream breaks (default: 30 with several, else 0)");
  cmd->add_option("--session", o->session, "Follow this session only (default: the kiosk, session after session)");
  cmd->add_option("--out", o->out, "Folder for <session>.glb")->required();
  cmd->add_option("--encoding", o->encoding, "Mesh positions: int16-delta (smallest), int16 or float32")
      ->check(CLI::IsMember({"int16-delta", "int16", "float32"}))
      ->capture_default_str();
  add_client_options(cmd, o->client);
  cmd->add_flag("--skip-texture", o->skip_texture, "Geometry only");
  cmd->add_flag("--json", o->json,
                "One JSON object per line: "
                "{\"event\":\"topology\"|\"mesh\"|\"texture\"|\"status\"|\"avatar\","
                "\"session\",...,\"total_bytes\"}");
  cmd->footer(
      "mesh events: latency_ms is the time from the version being ready on the daemon to its "
      "arrival here (both clocks: keep them in sync across machines); the state a late subscriber "
      "is sent first carries age_ms instead (how old that version is), as it was ready before the "
      "subscription.");
  cmd->add_flag("--exit-when-finished", o->exit_when_finished, "Exit after the first session finishes");
  cmd->add_flag("--no-rig", o->no_rig,
                "Do not fetch the daemon's final GLB (GetAvatar) when a session finishes; keep the one built from "
                "the stream (it has the 53 morph targets too)");
  cmd->callback([o] { Watcher(*o).run(); });
});

}  // namespace
}  // namespace headcast::cli
