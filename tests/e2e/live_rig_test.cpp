// Issue 12, items 6 and 7 end to end: the rig reaches a live client (the GLB `headcast
// watch` writes from the stream has the daemon's 53 morph targets and validates), and
// WatchPose carries the 53 expression weights of every tracked frame.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/e2e/e2e_support.h"

namespace headcast::e2e {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

class LiveRig : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    service::DaemonConfig c = test_config();
    c.out_dir = scratch_dir() + "/rig_out";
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
service::Daemon* LiveRig::daemon_ = nullptr;
std::string* LiveRig::out_dir_ = nullptr;

// The JSON chunk of a GLB; null if it is not one.
nlohmann::json glb_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> b((std::istreambuf_iterator<char>(in)), {});
  if (b.size() < 20 || std::memcmp(b.data(), "glTF", 4) != 0) return nullptr;
  uint32_t n = 0;
  std::memcpy(&n, b.data() + 12, 4);
  if (20 + size_t{n} > b.size()) return nullptr;
  return nlohmann::json::parse(std::string(b.data() + 20, n));
}

// A finished session with a mesh, from ListSessions (the last 32 finished are kept).
std::string finished_session_with_mesh(int port) {
  for (auto deadline = std::chrono::steady_clock::now() + 60s; std::chrono::steady_clock::now() < deadline;) {
    grpc::ClientContext ctx;
    v1::ListSessionsResponse r;
    if (stub(port)->ListSessions(&ctx, {}, &r).ok())
      for (const auto& s : r.sessions())
        if (s.state() == v1::FINISHED && s.mesh_version() > 0) return s.session_id();
    std::this_thread::sleep_for(50ms);
  }
  return "";
}

TEST_F(LiveRig, WatchGlbFromTheStreamHasThe53MorphTargetsAndValidates) {
  // One session by id: the daemon sends its final state (status, topology, mesh, textures)
  // and ends the stream, so a client slowed by a loaded machine cannot miss its end.
  // --no-rig: the file stays the one built from the stream (no GetAvatar at the end).
  const std::string session = finished_session_with_mesh(port());
  ASSERT_FALSE(session.empty()) << "no finished session with a mesh within 60 s";
  const std::string out = scratch_dir() + "/rig_watch";
  const std::string cmd = "timeout 60 '" + std::string(HEADCAST_TEST_BINARY_DIR) + "/client/headcast' watch " +
                          address(port()) + " --session " + session + " --out '" + out + "' --json --no-rig";
  std::string stdout_text;
  ASSERT_EQ(run_command(cmd, stdout_text), 0) << stdout_text;
  std::string id;
  std::istringstream in(stdout_text);
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_NE(j["event"], "avatar") << "--no-rig fetched the rig";
    if (j["event"] == "mesh") id = j["session"];
  }
  EXPECT_EQ(id, session);
  ASSERT_FALSE(id.empty()) << stdout_text;
  const std::string glb = out + "/" + id + ".glb";
  const nlohmann::json gltf = glb_json(glb);
  ASSERT_FALSE(gltf.is_null()) << glb;
  ASSERT_FALSE(gltf["meshes"].empty());
  for (const auto& prim : gltf["meshes"][0]["primitives"])
    EXPECT_EQ(prim["targets"].size(), 53u) << "every primitive has the rig";
  // The daemon's own GLB of the same session (--out-dir) has the same target names.
  const std::string own = *out_dir_ + "/" + id + ".glb";
  for (auto deadline = std::chrono::steady_clock::now() + 20s; !fs::exists(own) && std::chrono::steady_clock::now() < deadline;)
    std::this_thread::sleep_for(20ms);  // written by the daemon's store thread
  const nlohmann::json daemon = glb_json(own);
  ASSERT_FALSE(daemon.is_null()) << own;
  EXPECT_EQ(gltf["meshes"][0]["extras"]["targetNames"], daemon["meshes"][0]["extras"]["targetNames"]);
  EXPECT_EQ(gltf["meshes"][0]["extras"]["targetNames"].size(), 53u);
  std::string log;
  EXPECT_EQ(gltf_validator_errors(glb, log), 0) << log;
}

// The rig goes with a stream's first Topology only: a kiosk-following stream's later
// sessions get the Topology without it (the client keeps the one it has).
TEST_F(LiveRig, AStreamGetsTheRigWithItsFirstTopologyOnly) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 60s);  // a generous bound, not a timing
  auto reader = stub(port())->Subscribe(&ctx, {});
  std::vector<int> targets;  // expression_basis targets of each Topology received
  v1::AvatarUpdate u;
  while (targets.size() < 2 && reader->Read(&u))
    if (u.has_topology()) targets.push_back(u.topology().expression_basis().targets_size());
  ctx.TryCancel();
  reader->Finish();
  ASSERT_EQ(targets.size(), 2u) << "two sessions within 60 s";
  EXPECT_EQ(targets[0], 53);
  EXPECT_EQ(targets[1], 0);
}

TEST_F(LiveRig, WatchPoseCarriesThe53ExpressionWeightsOfEveryTrackedFrame) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 60s);  // a generous bound, not a timing
  auto reader = stub(port())->WatchPose(&ctx, {});
  int found = 0, seen = 0;
  v1::Pose p;
  while (found < 10 && reader->Read(&p)) {
    ++seen;
    if (!p.found()) {
      EXPECT_EQ(p.expression_weights_size(), 0) << "no face, no expression";
      continue;
    }
    ++found;
    ASSERT_EQ(p.expression_weights_size(), 53);
    for (float w : p.expression_weights()) {
      EXPECT_GE(w, 0.f);
      EXPECT_LE(w, 1.f);
    }
  }
  ctx.TryCancel();
  reader->Finish();
  EXPECT_EQ(found, 10) << "after " << seen << " poses";
}

}  // namespace
}  // namespace headcast::e2e
