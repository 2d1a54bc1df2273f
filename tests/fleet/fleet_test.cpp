// The fleet on loopback: kiosks (in-process headcastd with --publish) -> a nats-server of
// each test's own -> relays -> subscribers. What must hold (issue 14): every subscriber
// ends with its kiosk's final versions, a relay's death costs its clients nothing, NATS
// may die and come back, a late joiner gets the full state, and strangers are refused.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "core/common/error.h"
#include "service/daemon.h"
#include "service/relay/relay.h"
#include "tests/e2e/e2e_support.h"
#include "tests/fleet/fleet_support.h"

namespace headcast::fleet_test {
namespace {

using namespace std::chrono_literals;

#define REQUIRE_NATS() \
  if (!nats_server_installed()) GTEST_SKIP() << "nats-server is not installed (scripts/setup.sh)"

std::vector<v1::SessionInfo> list_sessions(const std::string& address,
                                           const std::string& kiosk = "",
                                           const std::string& token = "",
                                           grpc::Status* status = nullptr) {
  grpc::ClientContext ctx;
  if (!token.empty()) ctx.AddMetadata("authorization", "Bearer " + token);
  v1::ListSessionsRequest req;
  req.set_kiosk(kiosk);
  v1::ListSessionsResponse resp;
  const grpc::Status s = stub_at(address)->ListSessions(&ctx, req, &resp);
  if (status) *status = s;
  return {resp.sessions().begin(), resp.sessions().end()};
}

v1::Stats stats(int port) {
  grpc::ClientContext ctx;
  v1::Stats s;
  stub_at(e2e::address(port))->GetStats(&ctx, v1::GetStatsRequest{}, &s);
  return s;
}

std::string get_avatar(const std::string& address, const std::string& session,
                       const std::string& kiosk = "") {
  grpc::ClientContext ctx;
  v1::GetAvatarRequest req;
  req.set_session_id(session);
  req.set_kiosk(kiosk);
  auto reader = stub_at(address)->GetAvatar(&ctx, req);
  std::string glb;
  v1::AvatarChunk c;
  while (reader->Read(&c)) glb += c.data();
  return reader->Finish().ok() ? glb : "";
}

// The first finished session of a kiosk with a textured mesh, read from the kiosk itself.
std::optional<v1::SessionInfo> finished_session(int kiosk_port, const std::string& other_than = "") {
  for (const v1::SessionInfo& s : list_sessions(e2e::address(kiosk_port)))
    if (s.state() == v1::FINISHED && s.mesh_version() > 0 && s.texture_version() > 0 &&
        s.session_id() != other_than)
      return s;
  return std::nullopt;
}

// The subscriber has `final` exactly: mesh and every texture at the kiosk's final versions.
bool has_final(const FleetSubscriber& sub, const v1::SessionInfo& final) {
  const auto sessions = sub.sessions();
  auto it = sessions.find(final.session_id());
  if (it == sessions.end()) return false;
  const FleetSubscriber::Session& s = it->second;
  if (!s.topology || !s.finished || s.mesh_version != final.mesh_version() ||
      s.texture_versions.empty())
    return false;
  for (const auto& [m, v] : s.texture_versions)
    if (v != final.texture_version()) return false;
  return true;
}

// Until the relay knows the kiosk (its stream exists: the kiosk has connected to NATS).
bool kiosk_known(const std::string& relay, const std::string& kiosk,
                 const std::string& token = "") {
  return wait_until(
      [&] {
        grpc::Status s;
        list_sessions(relay, kiosk, token, &s);
        return s.ok();
      },
      30s);
}

// A phone pushes the clip (one person: one session) until the kiosk has finished a
// textured avatar from it: on a loaded machine the tracker can miss the one good frontal
// frame of a pass, so up to three passes.
std::optional<v1::SessionInfo> push_until_finished(int kiosk_port, const std::string& other_than = "") {
  std::optional<v1::SessionInfo> final;
  for (int pass = 0; pass < 3 && !final; ++pass) {
    std::string out;
    EXPECT_EQ(
        e2e::run_command("timeout 60 '" + headcast_binary() + "' push '" + e2e::head_turn_clip() +
                             "' --to " + e2e::address(kiosk_port) + " 2>&1",
                         out),
        0)
        << out;
    wait_until([&] { return (final = finished_session(kiosk_port, other_than)).has_value(); }, 20s);
  }
  return final;
}

relay::RelayConfig relay_config(const NatsServer& nats) {
  relay::RelayConfig c;
  c.nats.url = nats.url();
  c.listen = "127.0.0.1:0";
  return c;
}

TEST(Fleet, TwoKiosksTwoRelaysTwoHundredSubscribersAllEndWithTheFinalVersions) {
  REQUIRE_NATS();
  NatsServer nats;
  // Kiosk a: the bundled sample video as its camera. Kiosk b: no camera of its own, a
  // phone pushes the test clip into it.
  service::DaemonConfig ca = kiosk_config(nats.url(), "a");
  ca.source = "file:" HEADCAST_TEST_DATA_DIR "/samples/head_turn.avi?realtime=1&loop=1";
  service::DaemonConfig cb = pushed_kiosk_config(nats.url(), "b");
  service::Daemon a(ca), b(cb);
  relay::Relay r1(relay_config(nats)), r2(relay_config(nats));
  const std::string relays[2] = {e2e::address(r1.port()), e2e::address(r2.port())};
  for (const std::string& r : relays) ASSERT_TRUE(kiosk_known(r, "a") && kiosk_known(r, "b"));

  std::vector<std::unique_ptr<FleetSubscriber>> subs_a, subs_b;
  for (int i = 0; i < 100; ++i) {
    subs_a.push_back(std::make_unique<FleetSubscriber>(relays[i % 2], "a"));
    subs_b.push_back(std::make_unique<FleetSubscriber>(relays[i % 2], "b"));
  }
  // Kiosk b's person: a pass of the clip, then gone (the session finishes by itself).
  std::optional<v1::SessionInfo> final_b = push_until_finished(b.port());
  ASSERT_TRUE(final_b) << "kiosk b made no textured avatar from the pushed clip";
  // Kiosk a's person never leaves the looping sample: the operator ends the session once
  // it has a textured avatar.
  ASSERT_TRUE(wait_until(
      [&] {
        for (const auto& s : list_sessions(e2e::address(a.port())))
          if (s.state() == v1::LIVE && s.texture_version() > 0) return true;
        return false;
      },
      60s))
      << "kiosk a never had a textured avatar";
  {
    grpc::ClientContext ctx;
    v1::SessionInfo info;
    ASSERT_TRUE(stub_at(e2e::address(a.port()))
                    ->FinaliseSession(&ctx, v1::FinaliseSessionRequest{}, &info)
                    .ok());
  }
  std::optional<v1::SessionInfo> final_a;
  ASSERT_TRUE(wait_until([&] { return (final_a = finished_session(a.port())).has_value(); }, 60s));

  const auto all_final = [&] {
    for (const auto& s : subs_a)
      if (!has_final(*s, *final_a)) return false;
    for (const auto& s : subs_b)
      if (!has_final(*s, *final_b)) return false;
    return true;
  };
  EXPECT_TRUE(wait_until(all_final, 90s));
  int ok_a = 0, ok_b = 0;
  for (const auto& s : subs_a) ok_a += has_final(*s, *final_a);
  for (const auto& s : subs_b) ok_b += has_final(*s, *final_b);
  EXPECT_EQ(ok_a, 100) << "kiosk a's final: mesh " << final_a->mesh_version() << ", texture "
                       << final_a->texture_version();
  EXPECT_EQ(ok_b, 100) << "kiosk b's final: mesh " << final_b->mesh_version() << ", texture "
                       << final_b->texture_version();
  for (auto& s : subs_a) s->cancel();
  for (auto& s : subs_b) s->cancel();
}

std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> out;
  std::stringstream ss(text);
  for (std::string line; std::getline(ss, line);)
    if (!line.empty() && line[0] == '{') out.push_back(nlohmann::json::parse(line, nullptr, false));
  return out;
}

TEST(Fleet, ClientsOfAKilledRelayFailOverAndMissNoFinalVersion) {
  REQUIRE_NATS();
  NatsServer nats;
  // The bundled sample: its person never leaves, so the session is still live when the
  // relay dies, and the operator ends it afterwards.
  service::DaemonConfig c = kiosk_config(nats.url(), "k");
  c.source = "file:" HEADCAST_TEST_DATA_DIR "/samples/head_turn.avi?realtime=1&loop=1";
  service::Daemon kiosk(c);
  const int p1 = free_port(), p2 = free_port();
  const std::string log = e2e::scratch_dir() + "/relay";
  Child r1({headcast_binary(), "relay", "--nats", nats.url(), "--listen",
            "127.0.0.1:" + std::to_string(p1)},
           log + "1");
  Child r2({headcast_binary(), "relay", "--nats", nats.url(), "--listen",
            "127.0.0.1:" + std::to_string(p2)},
           log + "2");
  ASSERT_TRUE(wait_until(
      [&] { return e2e::health_status(p1, "") == 1 && e2e::health_status(p2, "") == 1; }, 30s))
      << r1.err() << r2.err();
  ASSERT_TRUE(kiosk_known("127.0.0.1:" + std::to_string(p1), "k"));
  std::vector<std::unique_ptr<Child>> watchers;
  std::vector<std::string> outs;
  for (int i = 0; i < 4; ++i) {
    outs.push_back(e2e::scratch_dir() + "/failover_" + std::to_string(i));
    watchers.push_back(std::make_unique<Child>(
        std::vector<std::string>{headcast_binary(), "watch", "127.0.0.1:" + std::to_string(p1),
                                 "127.0.0.1:" + std::to_string(p2), "--kiosk", "k", "--out",
                                 outs.back(), "--json", "--exit-when-finished", "--reconnect-for",
                                 "30"},
        outs.back()));
  }
  // Mid-session: every watcher has a first mesh of a session it saw live.
  ASSERT_TRUE(wait_until(
      [&] {
        for (auto& w : watchers)
          if (w->out().find("\"event\":\"mesh\"") == std::string::npos) return false;
        return true;
      },
      60s))
      << watchers[0]->out() << watchers[0]->err();
  r1.kill_now();
  ASSERT_TRUE(wait_until(
      [&] {
        for (auto& w : watchers)
          if (w->out().find("\"event\":\"reconnect\"") == std::string::npos) return false;
        return true;
      },
      30s))
      << watchers[0]->out() << watchers[0]->err();
  {
    grpc::ClientContext ctx;
    v1::SessionInfo info;
    ASSERT_TRUE(stub_at(e2e::address(kiosk.port()))
                    ->FinaliseSession(&ctx, v1::FinaliseSessionRequest{}, &info)
                    .ok());
  }
  for (size_t i = 0; i < watchers.size(); ++i) {
    ASSERT_EQ(watchers[i]->wait(60s), 0) << watchers[i]->out() << watchers[i]->err();
    const auto events = json_lines(watchers[i]->out());
    std::string session;
    std::map<std::string, uint64_t> last_mesh, last_texture;  // by session
    bool reconnected = false;
    for (const auto& e : events) {
      if (e.is_discarded()) continue;
      if (e["event"] == "reconnect") reconnected = true;
      if (e["event"] == "avatar") session = e["session"];
      if (e["event"] == "mesh") {
        uint64_t& last = last_mesh[e["session"]];
        EXPECT_GT(e["version"].get<uint64_t>(), last)
            << "the GLB went back to an older version: " << watchers[i]->out();
        last = e["version"];
      }
      if (e["event"] == "texture") {
        uint64_t& last = last_texture[e["session"]];
        EXPECT_GE(e["version"].get<uint64_t>(), last)
            << "an older texture replaced a newer one: " << watchers[i]->out();
        last = e["version"];
      }
    }
    EXPECT_TRUE(reconnected) << watchers[i]->out();
    ASSERT_FALSE(session.empty()) << "no final rig: " << watchers[i]->out();
    v1::SessionInfo final;
    for (const auto& s : list_sessions(e2e::address(kiosk.port())))
      if (s.session_id() == session) final = s;
    EXPECT_EQ(last_mesh[session], final.mesh_version()) << watchers[i]->out();
    EXPECT_EQ(last_texture[session], final.texture_version()) << watchers[i]->out();
    // The rig it kept is the kiosk's own, byte for byte (from the object store, via relay 2).
    std::ifstream in(outs[i] + "/" + session + ".glb", std::ios::binary);
    const std::string kept((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(kept, get_avatar(e2e::address(kiosk.port()), session))
        << "the kept GLB is not the kiosk's final rig";
  }
}

TEST(Fleet, NatsDiesAndComesBackKiosksKeepReconstructingRelaysResume) {
  REQUIRE_NATS();
  NatsServer nats;
  service::Daemon a(kiosk_config(nats.url(), "a")), b(kiosk_config(nats.url(), "b"));
  relay::Relay relay(relay_config(nats));
  ASSERT_TRUE(kiosk_known(e2e::address(relay.port()), "a") &&
              kiosk_known(e2e::address(relay.port()), "b"));
  FleetSubscriber sa(e2e::address(relay.port()), "a"), sb(e2e::address(relay.port()), "b");
  const auto meshes = [](const FleetSubscriber& s) {
    std::set<std::pair<std::string, uint64_t>> out;
    for (const auto& [id, session] : s.sessions())
      for (uint64_t v : session.mesh_versions) out.insert({id, v});
    return out;
  };
  ASSERT_TRUE(wait_until([&] { return !meshes(sa).empty() && !meshes(sb).empty(); }, 60s));

  nats.kill_now();
  const uint64_t ra = stats(a.port()).reconstructions(), rb = stats(b.port()).reconstructions();
  // Without NATS: both kiosks go on, say so and count the outage; the relay stops serving.
  EXPECT_TRUE(wait_until(
      [&] {
        const v1::Stats x = stats(a.port()), y = stats(b.port());
        return x.reconstructions() >= ra + 2 && y.reconstructions() >= rb + 2 &&
               !x.nats_connected() && !y.nats_connected() && x.nats_outages() >= 1 &&
               y.nats_outages() >= 1;
      },
      60s))
      << "the kiosks stopped reconstructing or did not notice the outage";
  EXPECT_TRUE(wait_until([&] { return e2e::health_status(relay.port(), "") == 2; }, 20s))
      << "relay still SERVING";
  const auto before_a = meshes(sa), before_b = meshes(sb);

  nats.start();
  ASSERT_TRUE(nats.wait_ready(20s));
  EXPECT_TRUE(wait_until([&] { return e2e::health_status(relay.port(), "") == 1; }, 30s))
      << "relay not SERVING again";
  EXPECT_TRUE(wait_until(
      [&] { return stats(a.port()).nats_connected() && stats(b.port()).nats_connected(); }, 30s));
  // The relay's streams resume: meshes they had not had before the outage arrive.
  const auto newer = [&](const FleetSubscriber& s,
                         const std::set<std::pair<std::string, uint64_t>>& before) {
    for (const auto& m : meshes(s))
      if (!before.count(m)) return true;
    return false;
  };
  EXPECT_TRUE(wait_until([&] { return newer(sa, before_a) && newer(sb, before_b); }, 60s));
}

TEST(Fleet, ALateJoinerThroughARelayGetsTopologyLatestMeshAndTextures) {
  REQUIRE_NATS();
  NatsServer nats;
  service::Daemon kiosk(pushed_kiosk_config(nats.url(), "late"));
  const std::optional<v1::SessionInfo> final = push_until_finished(kiosk.port());
  ASSERT_TRUE(final) << "the kiosk made no textured avatar from the pushed clip";
  // Both the session and the relay come after it all happened.
  relay::Relay relay(relay_config(nats));
  const std::string addr = e2e::address(relay.port());
  ASSERT_TRUE(wait_until(
      [&] {
        for (const auto& s : list_sessions(addr, "late"))
          if (s.session_id() == final->session_id() && s.state() == v1::FINISHED) return true;
        return false;
      },
      30s));
  FleetSubscriber late(addr, "late", "", final->session_id());
  EXPECT_TRUE(wait_until([&] { return late.done(); }, 30s))
      << "the stream of a finished session did not end";
  EXPECT_TRUE(late.finish().ok());
  EXPECT_TRUE(has_final(late, *final))
      << "mesh " << final->mesh_version() << ", texture " << final->texture_version();
  const auto got = late.sessions()[final->session_id()];
  EXPECT_EQ(got.texture_versions.size(), 3u) << "skin, head and eyes";
  // The relay's GetAvatar is the kiosk's final rig, byte for byte.
  const std::string direct = get_avatar(e2e::address(kiosk.port()), final->session_id());
  ASSERT_FALSE(direct.empty());
  EXPECT_EQ(get_avatar(addr, final->session_id(), "late"), direct);
}

// Issue 12: the rig (Topology.expression_basis, ~2.6 MB) goes in the first Topology of a
// Subscribe stream only, through a relay as from the daemon: a subscriber that follows the
// kiosk through two sessions gets it once, and a new stream starts with it again.
TEST(Fleet, ARelaySendsTheRigInTheFirstTopologyOfAStreamOnly) {
  REQUIRE_NATS();
  NatsServer nats;
  service::Daemon kiosk(pushed_kiosk_config(nats.url(), "rig"));
  relay::Relay relay(relay_config(nats));
  const std::string addr = e2e::address(relay.port());
  ASSERT_TRUE(kiosk_known(addr, "rig"));
  FleetSubscriber follower(addr, "rig");
  const std::optional<v1::SessionInfo> first = push_until_finished(kiosk.port());
  ASSERT_TRUE(first) << "the kiosk made no textured avatar from the first push";
  const std::optional<v1::SessionInfo> second = push_until_finished(kiosk.port(), first->session_id());
  ASSERT_TRUE(second) << "the kiosk made no textured avatar from the second push";
  ASSERT_TRUE(wait_until([&] { return has_final(follower, *first) && has_final(follower, *second); }, 60s))
      << "the follower did not get both sessions' final versions";
  const std::vector<int> targets = follower.topology_rig_targets();
  ASSERT_GE(targets.size(), 2u);
  EXPECT_EQ(targets[0], 53) << "the first Topology of the stream carries the 53 targets";
  for (size_t i = 1; i < targets.size(); ++i)
    EXPECT_EQ(targets[i], 0) << "Topology " << i << " of the stream repeated the rig";
  FleetSubscriber fresh(addr, "rig", "", second->session_id());
  ASSERT_TRUE(wait_until([&] { return fresh.done(); }, 30s));
  ASSERT_FALSE(fresh.topology_rig_targets().empty());
  EXPECT_EQ(fresh.topology_rig_targets()[0], 53) << "a new stream starts with the rig";
}

TEST(Fleet, WrongCredentialsOrAWrongTokenAreRefusedWithAClearError) {
  REQUIRE_NATS();
  NatsServer nats("hc", "s3cret");
  const std::string pw = e2e::scratch_dir() + "/nats-password",
                    bad = e2e::scratch_dir() + "/nats-bad-password";
  std::ofstream(pw) << "s3cret\n";
  std::ofstream(bad) << "guess\n";
  // A kiosk with the wrong password does not start: NATS said no, and retrying cannot help.
  service::DaemonConfig wrong = kiosk_config(nats.url(), "sec");
  wrong.publish.nats.user = "hc";
  wrong.publish.nats.password_file = bad;
  try {
    service::Daemon d(wrong);
    ADD_FAILURE() << "a kiosk started with a wrong NATS password";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Authorization"), std::string::npos) << e.what();
  }
  relay::RelayConfig rc = relay_config(nats);
  rc.nats.user = "hc";
  rc.nats.password_file = bad;
  try {
    relay::Relay r(rc);
    ADD_FAILURE() << "a relay started with a wrong NATS password";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Authorization"), std::string::npos) << e.what();
  }

  // The right password; the kiosk wants a bearer token, and so do the relays for it.
  const std::string token_file = e2e::scratch_dir() + "/kiosk-token";
  std::ofstream(token_file) << "kiosk-token-42\n";
  service::DaemonConfig c = kiosk_config(nats.url(), "sec");
  c.publish.nats.user = "hc";
  c.publish.nats.password_file = pw;
  c.token_file = token_file;
  service::Daemon kiosk(c);
  rc.nats.password_file = pw;
  relay::Relay relay(rc);
  const std::string addr = e2e::address(relay.port());
  grpc::Status s;
  ASSERT_TRUE(wait_until(
      [&] {
        list_sessions(addr, "sec", "", &s);
        return s.error_code() == grpc::StatusCode::UNAUTHENTICATED;
      },
      30s))
      << s.error_message();
  EXPECT_NE(s.error_message().find("needs 'authorization: Bearer"), std::string::npos)
      << s.error_message();
  list_sessions(addr, "sec", "kiosk-token-41", &s);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(s.error_message(), "wrong token for kiosk 'sec'");
  list_sessions(addr, "sec", "kiosk-token-42", &s);
  EXPECT_TRUE(s.ok()) << s.error_message();
  list_sessions(addr, "nobody", "", &s);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND) << s.error_message();

  FleetSubscriber stranger(addr, "sec", "kiosk-token-41");
  EXPECT_EQ(stranger.finish().error_code(), grpc::StatusCode::UNAUTHENTICATED);
  FleetSubscriber friendly(addr, "sec", "kiosk-token-42");
  EXPECT_TRUE(wait_until(
      [&] {
        for (const auto& [id, session] : friendly.sessions())
          if (session.topology) return true;
        return false;
      },
      60s));
  // `headcast watch` says so in one line and does not retry a refusal.
  std::string out;
  EXPECT_NE(e2e::run_command("HEADCAST_TOKEN=nope timeout 20 '" + headcast_binary() + "' watch " +
                                 addr + " " + addr + " --kiosk sec --out '" + e2e::scratch_dir() +
                                 "/refused' 2>&1",
                             out),
            0);
  EXPECT_NE(out.find("UNAUTHENTICATED: wrong token for kiosk 'sec'"), std::string::npos) << out;
}

}  // namespace
}  // namespace headcast::fleet_test
