// headcastd end to end, in-process on 127.0.0.1 with an ephemeral port: the rendered
// head-turn clip (e2e_support.h) is the daemon's virtual camera, looping, so a new kiosk
// session starts every ~1.8 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "tests/e2e/e2e_support.h"

namespace headcast::e2e {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Kind = v1::AvatarUpdate::KindCase;

class LiveDaemon : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    service::DaemonConfig c = test_config();
    c.out_dir = scratch_dir() + "/live_out";
    out_dir_ = new std::string(c.out_dir);
    daemon_ = new service::Daemon(c);
  }
  static void TearDownTestSuite() {
    delete daemon_;
    delete out_dir_;
  }
  static int port() { return daemon_->port(); }
  static service::Daemon* daemon_;
  static std::string* out_dir_;
};
service::Daemon* LiveDaemon::daemon_ = nullptr;
std::string* LiveDaemon::out_dir_ = nullptr;

v1::SessionInfo session_info(int port, const std::string& id) {
  grpc::ClientContext ctx;
  v1::ListSessionsResponse r;
  EXPECT_TRUE(stub(port)->ListSessions(&ctx, {}, &r).ok());
  for (const auto& s : r.sessions())
    if (s.session_id() == id) return s;
  return {};
}

uint64_t last_mesh_version(const std::vector<RecordingSubscriber::Event>& events) {
  uint64_t v = 0;
  for (const auto& e : events)
    if (e.kind == Kind::kMesh) v = e.version;
  return v;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

TEST_F(LiveDaemon, ASubscriberGetsStatusTopologyThenMeshUpdatesOfEachSession) {
  RecordingSubscriber sub(port());
  const std::string id = sub.wait_for_complete_session(30s);
  ASSERT_FALSE(id.empty()) << "no complete session within 30 s";
  const auto events = sub.events_of(id);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.front().kind, Kind::kStatus);
  int topologies = 0;
  size_t topology_at = 0, first_mesh_at = events.size();
  uint64_t previous = 0;
  int meshes = 0, textures = 0;
  for (size_t i = 0; i < events.size(); ++i) {
    const auto& e = events[i];
    if (e.kind == Kind::kTopology) ++topologies, topology_at = i;
    if (e.kind == Kind::kTexture) ++textures;
    if (e.kind != Kind::kMesh) continue;
    ++meshes;
    first_mesh_at = std::min(first_mesh_at, i);
    EXPECT_GT(e.version, previous) << "mesh versions must increase";
    previous = e.version;
    EXPECT_LE(e.bytes, 100u * 1024) << "a mesh update must stay under 100 KB";
  }
  EXPECT_EQ(topologies, 1);
  EXPECT_LT(topology_at, first_mesh_at);
  // The clip has a far and then a closer frontal view: two shapes.
  EXPECT_GE(meshes, 2);
  EXPECT_EQ(previous, session_info(port(), id).mesh_version());
  std::cout << "[ e2e ] session " << id << ": " << meshes << " mesh updates, " << textures
            << " texture chunks (0 until the texture pipeline is wired in)\n";
}

TEST_F(LiveDaemon, TwentyConcurrentSubscribersAllGetTheFinalVersion) {
  std::vector<std::unique_ptr<RecordingSubscriber>> subs;
  for (int i = 0; i < 20; ++i) subs.push_back(std::make_unique<RecordingSubscriber>(port()));
  const std::string id = subs[0]->wait_for_complete_session(30s);
  ASSERT_FALSE(id.empty());
  const uint64_t final_version = session_info(port(), id).mesh_version();
  ASSERT_GE(final_version, 1u);
  for (auto& s : subs) {
    ASSERT_TRUE(s->wait_for_finished(id, 10s));
    EXPECT_EQ(last_mesh_version(s->events_of(id)), final_version);
  }
}

// The sessions a subscriber saw from their very beginning (the status of mesh version 0
// before any mesh): every mesh of those was sent live, none is the replay of an older
// version to a late joiner, so each one's latency is the daemon's, without exceptions.
std::set<std::string> sessions_seen_from_start(const std::vector<RecordingSubscriber::Event>& events) {
  std::set<std::string> fresh, with_mesh;
  for (const auto& e : events) {
    if (e.kind == Kind::kMesh) with_mesh.insert(e.session);
    if (e.kind == Kind::kStatus && e.version == 0 && !with_mesh.count(e.session)) fresh.insert(e.session);
  }
  return fresh;
}

// A session other than `not_this` that `sub` saw from its start to FINISHED, or "".
std::string next_complete_session(const RecordingSubscriber& sub, const std::string& not_this,
                                  std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto events = sub.events();
    const auto fresh = sessions_seen_from_start(events);
    for (const auto& e : events)
      if (e.session != not_this && fresh.count(e.session) && e.kind == Kind::kStatus && e.state == v1::FINISHED)
        return e.session;
    if (std::chrono::steady_clock::now() > deadline) return "";
    std::this_thread::sleep_for(20ms);  // polling a condition, with a generous deadline
  }
}

TEST_F(LiveDaemon, ASlowSubscriberDoesNotDelayTheOthers) {
  // 300 ms per message: the ~1 MB topology alone keeps its gRPC thread blocked in
  // flow control while the others are served.
  RecordingSubscriber slow(port(), 300ms);
  std::vector<std::unique_ptr<RecordingSubscriber>> fast;
  for (int i = 0; i < 5; ++i) fast.push_back(std::make_unique<RecordingSubscriber>(port()));
  const std::string id = fast[0]->wait_for_complete_session(30s);
  ASSERT_FALSE(id.empty());
  // A second complete session, so that the slow client has fallen well behind; every fast
  // subscriber was connected before it began.
  const std::string id2 = next_complete_session(*fast[0], id, 30s);
  ASSERT_FALSE(id2.empty()) << "no second session within 30 s";
  ASSERT_NE(id2, id);
  std::vector<double> lat, below_1s;
  for (auto& f : fast) {
    ASSERT_TRUE(f->wait_for_finished(id2, 30s));
    const auto events = f->events();
    const auto fresh = sessions_seen_from_start(events);
    ASSERT_TRUE(fresh.count(id2)) << "each fast subscriber saw the second session from its start";
    for (const auto& e : events) {
      if (e.kind != Kind::kMesh || !fresh.count(e.session)) continue;
      lat.push_back(e.latency_ms);  // every live mesh message, none dropped
      if (e.latency_ms < 1000) below_1s.push_back(e.latency_ms);
    }
    EXPECT_EQ(last_mesh_version(f->events_of(id2)), session_info(port(), id2).mesh_version());
  }
  const size_t slow_msgs = slow.events().size();
  size_t fast_msgs = fast[0]->events().size();
  std::cout << "[ e2e ] with a slow subscriber: fast delivery p50 " << percentile(lat, 0.5) << " ms, max "
            << percentile(lat, 1.0) << " ms over " << lat.size() << " updates; slow client got " << slow_msgs
            << " messages, a fast one " << fast_msgs << "\n";
  ASSERT_FALSE(lat.empty());
  // Blocked behind the slow client (300 ms per message, seconds for the topology alone),
  // they would wait seconds for most messages. Every message counts: the worst one must
  // stay under 1.5 s, the median under 250 ms, and the messages under a second under
  // 500 ms. Measured on an idle 2-core machine: max 21-61 ms; with 5 parallel compiles
  // beside it (load 11): median 57 ms, one message of 1.29 s (CPU starvation, which
  // delays every client alike).
  EXPECT_LT(percentile(lat, 1.0), 1500.0) << "worst latency of " << lat.size() << " messages";
  EXPECT_LT(percentile(lat, 0.5), 250.0);
  EXPECT_LT(percentile(below_1s, 1.0), 500.0);
  // And by events, whatever the load: while the fast ones got two whole sessions, the
  // slow one, at 300 ms per message, got only a fraction of their messages.
  EXPECT_LT(slow_msgs, fast_msgs);
  EXPECT_LT(3 * slow_msgs, fast_msgs);
}

TEST_F(LiveDaemon, AClientThatDisconnectsMidStreamLeavesTheDaemonHealthy) {
  {
    RecordingSubscriber quitter(port());
    const auto end = std::chrono::steady_clock::now() + 10s;
    while (std::chrono::steady_clock::now() < end) {
      const auto ev = quitter.events();
      if (std::any_of(ev.begin(), ev.end(), [](const auto& e) { return e.kind == Kind::kTopology; })) break;
      std::this_thread::sleep_for(20ms);
    }
    quitter.cancel();
    EXPECT_EQ(quitter.finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  // Raw connection dropped mid-write: a client with a tiny deadline.
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + 50ms);
    auto reader = stub(port())->Subscribe(&ctx, {});
    v1::AvatarUpdate u;
    while (reader->Read(&u)) {
    }
    reader->Finish();
  }
  EXPECT_EQ(health_status(port(), ""), 1) << "SERVING";
  EXPECT_EQ(health_status(port(), "headcast.v1.Headcast"), 1) << "SERVING";

  RecordingSubscriber after(port());
  EXPECT_FALSE(after.wait_for_complete_session(30s).empty());
  // The two that left are unsubscribed (the stats count only the live one); the daemon
  // notices a cancelled stream asynchronously, so wait for it with a generous deadline.
  v1::Stats stats;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  for (;;) {
    grpc::ClientContext sctx;
    ASSERT_TRUE(stub(port())->GetStats(&sctx, {}, &stats).ok());
    if (stats.subscribers() <= 1u || std::chrono::steady_clock::now() > deadline) break;
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(stats.subscribers(), 1u);
}

TEST_F(LiveDaemon, WatchCommandWritesTheNewestAvatarAndItValidates) {
  const std::string out = scratch_dir() + "/watch_out";
  const std::string cmd = "timeout 60 '" + std::string(HEADCAST_TEST_BINARY_DIR) + "/client/headcast' watch " +
                          address(port()) + " --out '" + out + "' --json --exit-when-finished";
  std::string stdout_text;
  ASSERT_EQ(run_command(cmd, stdout_text), 0) << stdout_text;
  std::vector<nlohmann::json> lines;
  std::istringstream in(stdout_text);
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  ASSERT_FALSE(lines.empty());
  const std::string id = lines.back()["session"];
  std::vector<std::string> kinds;
  for (const auto& l : lines)
    if (l["session"] == id) kinds.push_back(l["event"]);
  const auto topo = std::find(kinds.begin(), kinds.end(), "topology");
  const auto mesh = std::find(kinds.begin(), kinds.end(), "mesh");
  ASSERT_NE(topo, kinds.end());
  ASSERT_NE(mesh, kinds.end());
  EXPECT_LT(topo - kinds.begin(), mesh - kinds.begin());
  // FINISHED ends the watch, after the full rig was fetched.
  EXPECT_EQ(kinds.back(), "avatar");
  const std::string glb = out + "/" + id + ".glb";
  ASSERT_TRUE(fs::exists(glb));
  std::string log;
  EXPECT_EQ(gltf_validator_errors(glb, log), 0) << log;
  // The daemon kept the same finished avatar in --out-dir.
  EXPECT_TRUE(fs::exists(*out_dir_ + "/" + id + ".glb"));

  // One finished session by id: its final state, then the stream ends by itself.
  const std::string out2 = scratch_dir() + "/watch_session";
  ASSERT_EQ(run_command("timeout 30 '" + std::string(HEADCAST_TEST_BINARY_DIR) + "/client/headcast' watch " +
                            address(port()) + " --session " + id + " --out '" + out2 + "' --json",
                        stdout_text),
            0)
      << stdout_text;
  EXPECT_NE(stdout_text.find("\"event\":\"topology\""), std::string::npos) << stdout_text;
  EXPECT_NE(stdout_text.find("\"event\":\"mesh\""), std::string::npos) << stdout_text;
  EXPECT_NE(stdout_text.find("\"event\":\"avatar\""), std::string::npos) << stdout_text;
  EXPECT_EQ(gltf_validator_errors(out2 + "/" + id + ".glb", log), 0) << log;
  // An unknown session is NOT_FOUND: a one-line error and a non-zero exit.
  EXPECT_NE(run_command("'" + std::string(HEADCAST_TEST_BINARY_DIR) + "/client/headcast' watch " + address(port()) +
                            " --session nobody --out '" + out2 + "' 2>&1",
                        stdout_text),
            0);
  EXPECT_NE(stdout_text.find("NOT_FOUND"), std::string::npos) << stdout_text;
}

TEST_F(LiveDaemon, GetAvatarServesTheLatestGlbInChunks) {
  RecordingSubscriber sub(port());
  const std::string id = sub.wait_for_complete_session(30s);
  ASSERT_FALSE(id.empty());
  grpc::ClientContext ctx;
  v1::GetAvatarRequest req;
  req.set_session_id(id);
  auto reader = stub(port())->GetAvatar(&ctx, req);
  std::string glb;
  v1::AvatarChunk c;
  uint64_t total = 0;
  int chunks = 0;
  while (reader->Read(&c)) {
    EXPECT_EQ(c.offset(), glb.size());
    EXPECT_LE(c.data().size(), 1u << 20);
    glb += c.data();
    total = c.total_size();
    ++chunks;
  }
  ASSERT_TRUE(reader->Finish().ok());
  EXPECT_EQ(glb.size(), total);
  EXPECT_GT(chunks, 1);
  const std::string path = scratch_dir() + "/get_avatar.glb";
  std::ofstream(path, std::ios::binary).write(glb.data(), static_cast<std::streamsize>(glb.size()));
  std::string log;
  EXPECT_EQ(gltf_validator_errors(path, log), 0) << log;

  grpc::ClientContext ctx2;
  req.set_session_id("no-such-session");
  auto missing = stub(port())->GetAvatar(&ctx2, req);
  while (missing->Read(&c)) {
  }
  EXPECT_EQ(missing->Finish().error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(LiveDaemon, WatchPoseStreamsPosesAtCameraRate) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 60s);  // a generous bound, not a timing
  auto reader = stub(port())->WatchPose(&ctx, {});
  std::vector<v1::Pose> poses;
  v1::Pose p;
  while (poses.size() < 20 && reader->Read(&p)) poses.push_back(p);
  ctx.TryCancel();
  reader->Finish();
  ASSERT_EQ(poses.size(), 20u);
  int found = 0;
  for (const auto& q : poses) found += q.found();
  EXPECT_GT(found, 0);
  // Camera rate: one pose per camera frame, in order. The clip is 10 fps, so the source
  // clock advances 100 ms per frame; a skipped frame (a loaded machine) shows as a gap in
  // the sequence, which the timestamps must match.
  for (size_t i = 1; i < poses.size(); ++i) {
    ASSERT_GT(poses[i].sequence(), poses[i - 1].sequence()) << i;
    const auto frames = static_cast<int64_t>(poses[i].sequence() - poses[i - 1].sequence());
    EXPECT_NEAR(poses[i].timestamp_us() - poses[i - 1].timestamp_us(), frames * 100000, 1000) << i;
  }
}

}  // namespace
}  // namespace headcast::e2e
