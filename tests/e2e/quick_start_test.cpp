// The README's quick start, as a newcomer runs it: headcastd with no source (the bundled
// sample, looping with an empty room between passes) and --out-dir, exactly as
// scripts/run.sh starts it. While it runs, finished, rigged avatars (53 ARKit morph
// targets) appear in the out dir; `headcast sessions` lists them and `headcast stats`
// shows the counters.
#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include "tests/client/cli_runner.h"
#include "tests/e2e/daemon_process.h"
#include "tests/e2e/e2e_support.h"

namespace headcast::e2e {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::vector<fs::path> glbs_in(const std::string& dir) {
  std::vector<fs::path> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".glb") found.push_back(e.path());
  return found;
}

TEST(QuickStart, TheDefaultDaemonWritesFinishedRiggedAvatarsWhileItRuns) {
  const std::string out = scratch_dir() + "/quick_start/avatars";
  // scripts/run.sh: headcastd --out-dir out/avatars (here a temp out dir and a free port).
  DaemonProcess d({"--out-dir", out, "--listen", "127.0.0.1:0"}, "quick_start");
  ASSERT_TRUE(d.wait_listening(60s)) << d.err();
  // The clip is 10 s, then 4 s of empty room: the session ends --gone-timeout (2 s) into
  // it. A generous deadline for 2 shared cores; the condition is what is waited for.
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (glbs_in(out).empty() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(200ms);
  const std::vector<fs::path> glbs = glbs_in(out);
  ASSERT_FALSE(glbs.empty()) << "no finished avatar in " << out << " within 60 s:\n" << d.err();

  const nlohmann::json gltf = headcast::testing::glb_json(glbs[0].string());
  ASSERT_TRUE(gltf.is_object()) << glbs[0] << " is not a GLB";
  ASSERT_FALSE(gltf["meshes"].empty());
  const nlohmann::json& mesh = gltf["meshes"][0];
  EXPECT_EQ(mesh["primitives"][0]["targets"].size(), 53u)
      << "the rig: 53 ARKit expression morph targets";
  EXPECT_EQ(mesh["extras"]["targetNames"].size(), 53u);

  // The operator's view: the finished session with its avatar file.
  const std::string id = glbs[0].stem().string();
  const CommandResult sessions = run_headcast("sessions " + d.address());
  ASSERT_EQ(sessions.exit_code, 0) << sessions.err;
  const size_t row = sessions.out.find(id);
  ASSERT_NE(row, std::string::npos) << sessions.out;
  const std::string line = sessions.out.substr(row, sessions.out.find('\n', row) - row);
  EXPECT_NE(line.find("finished"), std::string::npos) << line;
  EXPECT_NE(line.find(glbs[0].string()), std::string::npos) << line;
  const CommandResult json = run_headcast("sessions " + d.address() + " --json");
  ASSERT_EQ(json.exit_code, 0) << json.err;
  bool listed = false;
  const nlohmann::json parsed = nlohmann::json::parse(json.out);
  for (const auto& s : parsed["sessions"])
    listed = listed ||
             (s["session"] == id && s["state"] == "finished" && s["glb_path"] == glbs[0].string());
  EXPECT_TRUE(listed) << json.out;

  // The counters: frames went through, a session started and finished.
  const CommandResult stats = run_headcast("stats " + d.address() + " --json");
  ASSERT_EQ(stats.exit_code, 0) << stats.err;
  const nlohmann::json s = nlohmann::json::parse(stats.out);
  EXPECT_GT(s["frames_captured"].get<uint64_t>(), 100u);
  EXPECT_GT(s["frames_tracked"].get<uint64_t>(), 0u);
  EXPECT_GE(s["sessions_started"].get<uint64_t>(), 1u);
  EXPECT_GE(s["sessions_finished"].get<uint64_t>(), 1u);
  EXPECT_GE(s["reconstructions"].get<uint64_t>(), 1u);
  EXPECT_NE(s["source"].get<std::string>().find("head_turn.avi"), std::string::npos);
  const CommandResult text = run_headcast("stats " + d.address());
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("sessions     "), std::string::npos) << text.out;
  EXPECT_NE(text.out.find(" finished"), std::string::npos) << text.out;
  EXPECT_EQ(d.terminate(), 0) << d.err();
}

}  // namespace
}  // namespace headcast::e2e
