// The gRPC client commands against in-process daemons: hints when TLS is on one side only,
// `push` pacing itself to the daemon's rate limit (and its exit code), the session
// controls of `headcast sessions`, and `watch`'s readable lines.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <regex>
#include <sstream>

#include "tests/e2e/daemon_process.h"
#include "tests/e2e/e2e_support.h"

namespace headcast::e2e {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string shq(const std::string& s) { return "'" + s + "'"; }

TEST(OperatorCli, MixingTlsAndPlaintextGivesAHint) {
  const std::string dir = scratch_dir() + "/operator_tls";
  std::string out;
  ASSERT_EQ(
      run_command(
          "bash '" HEADCAST_TEST_SOURCE_DIR "/scripts/make-cert.sh' --out '" + dir + "' 2>&1", out),
      0)
      << out;
  service::DaemonConfig c = test_config();
  c.tls_cert = dir + "/cert.pem";
  c.tls_key = dir + "/key.pem";
  service::Daemon tls(c);
  // Plaintext client, TLS daemon.
  const CommandResult plain = run_headcast("stats " + address(tls.port()));
  EXPECT_EQ(plain.exit_code, 1);
  EXPECT_NE(plain.err.find("--tls-ca"), std::string::npos) << plain.err;
  EXPECT_NE(plain.err.find("TLS"), std::string::npos) << plain.err;
  // The certificate from make-cert.sh names 127.0.0.1 and localhost: both work.
  for (const std::string& host : {std::string("127.0.0.1:"), std::string("localhost:")}) {
    const CommandResult ok =
        run_headcast("stats " + host + std::to_string(tls.port()) + " --tls-ca " + shq(c.tls_cert));
    EXPECT_EQ(ok.exit_code, 0) << host << ": " << ok.err;
  }
  // TLS client, plaintext daemon.
  service::Daemon plaintext(test_config());
  const CommandResult mixed =
      run_headcast("stats " + address(plaintext.port()) + " --tls-ca " + shq(c.tls_cert));
  EXPECT_EQ(mixed.exit_code, 1);
  EXPECT_NE(mixed.err.find("leave out --tls-ca"), std::string::npos) << mixed.err;
  EXPECT_EQ(mixed.err.find("E1217"), std::string::npos) << "no raw gRPC log lines: " << mixed.err;
  EXPECT_EQ(std::count(mixed.err.begin(), mixed.err.end(), '\n'), 1) << mixed.err;
}

// "pushed N frames: A accepted, R refused"
std::array<int, 3> push_summary(const std::string& out) {
  std::smatch m;
  if (!std::regex_search(out, m,
                         std::regex("pushed (\\d+) frames: (\\d+) accepted, (\\d+) refused")))
    return {-1, -1, -1};
  return {std::stoi(m[1]), std::stoi(m[2]), std::stoi(m[3])};
}

TEST(OperatorCli, PushPacesItselfToTheDaemonsRateLimitAndExitsNonZeroOnRefusals) {
  // 30 stills of the clip, pushed as an image folder at 10 fps into a daemon taking 5.
  const std::string stills = scratch_dir() + "/push_stills";
  fs::create_directories(stills);
  cv::VideoCapture clip(head_turn_clip());
  std::vector<cv::Mat> frames;
  for (cv::Mat f; clip.read(f);) frames.push_back(f.clone());
  ASSERT_FALSE(frames.empty());
  for (int i = 0; i < 30; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/%03d.jpg", i);
    cv::imwrite(stills + name, frames[i % frames.size()]);
  }
  service::DaemonConfig c = test_config();
  const std::string wall = scratch_dir() + "/push_wall";  // a camera without anyone
  fs::create_directories(wall);
  cv::imwrite(wall + "/wall.png", cv::Mat(480, 640, CV_8UC3, cv::Scalar(120, 110, 90)));
  c.source = "images:" + wall + "?loop=1&fps=5";
  c.max_push_fps = 5;
  service::Daemon d(c);

  const CommandResult paced =
      run_headcast("push " + shq(stills) + " --to " + address(d.port()) + " --fps 10");
  const auto [sent, accepted, refused] = push_summary(paced.out);
  ASSERT_EQ(sent, 30) << paced.out << paced.err;
  // Unpaced, every second frame would be refused (15). The daemon announces its limit when
  // the call opens, so every frame goes below it, the first one included.
  EXPECT_EQ(accepted, 30) << paced.out << paced.err;
  EXPECT_EQ(refused, 0) << paced.out << paced.err;
  EXPECT_NE(paced.out.find("paced to the daemon's rate limit of 5 fps: frames went at 4.0 fps"),
            std::string::npos)
      << paced.out;
  EXPECT_EQ(paced.exit_code, 0) << paced.err;
  EXPECT_EQ(paced.err.find('\r'), std::string::npos) << "no progress bar off a terminal";

  // Frames the daemon refuses (over its byte limit, here every one) make the exit code
  // non-zero, with a few lines and a count, not a line per frame.
  service::DaemonConfig small = c;
  small.max_push_frame_bytes = 1000;
  service::Daemon tiny(small);
  const CommandResult learned =
      run_headcast("push " + shq(stills) + " --to " + address(tiny.port()) + " --fps 10");
  const auto [sent1, accepted1, refused1] = push_summary(learned.out);
  EXPECT_EQ(sent1, 30) << learned.out << learned.err;
  EXPECT_EQ(accepted1, 0);
  EXPECT_EQ(refused1, 30);
  EXPECT_EQ(learned.exit_code, 1) << "refused frames make the exit code non-zero";
  EXPECT_NE(learned.err.find("refused 30 of 30"), std::string::npos) << learned.err;
  EXPECT_LE(std::count(learned.err.begin(), learned.err.end(), '\n'), 12)
      << "no line per refused frame:\n"
      << learned.err;
  EXPECT_EQ(learned.err.find('\r'), std::string::npos) << "no progress bar off a terminal";

  // Below the limit from the start: everything accepted, exit 0.
  const CommandResult slow =
      run_headcast("push " + shq(stills) + " --to " + address(d.port()) + " --max-fps 3");
  const auto [sent2, accepted2, refused2] = push_summary(slow.out);
  EXPECT_EQ(sent2, 30) << slow.out << slow.err;
  EXPECT_EQ(accepted2, 30) << slow.out << slow.err;
  EXPECT_EQ(refused2, 0);
  EXPECT_EQ(slow.exit_code, 0) << slow.err;
}

TEST(OperatorCli, SessionsFinaliseAndResetTheLiveSession) {
  service::DaemonConfig c = test_config();
  c.gone_timeout_s = 30;  // only the commands end sessions here
  c.out_dir = scratch_dir() + "/operator_sessions";
  service::Daemon d(c);
  // Wait (generously) until a session is live.
  std::string live;
  for (int i = 0; i < 300 && live.empty(); ++i) {
    const CommandResult r = run_headcast("sessions " + address(d.port()) + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json parsed = nlohmann::json::parse(r.out);
    for (const auto& s : parsed["sessions"])
      if (s["state"] == "live" && s["mesh_version"].get<int>() > 0) live = s["session"];
    if (live.empty()) std::this_thread::sleep_for(100ms);
  }
  ASSERT_FALSE(live.empty());
  // An ID that is not the live session is refused, and nothing changes.
  const CommandResult wrong = run_headcast("sessions " + address(d.port()) + " --finalise nobody");
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_NE(wrong.err.find("'nobody' is not the live session"), std::string::npos) << wrong.err;
  const CommandResult fin = run_headcast("sessions " + address(d.port()) + " --finalise " + live);
  ASSERT_EQ(fin.exit_code, 0) << fin.err;
  EXPECT_NE(fin.out.find("finalised " + live), std::string::npos) << fin.out;
  for (int i = 0; i < 200 && !fs::exists(c.out_dir + "/" + live + ".glb"); ++i)
    std::this_thread::sleep_for(50ms);
  EXPECT_TRUE(fs::exists(c.out_dir + "/" + live + ".glb"));
  // The face is still there: a new session starts; --reset (no ID: the live one) discards it.
  std::string next;
  for (int i = 0; i < 300 && next.empty(); ++i) {
    const CommandResult r = run_headcast("sessions " + address(d.port()) + " --json");
    const nlohmann::json parsed = nlohmann::json::parse(r.out);
    for (const auto& s : parsed["sessions"])
      if (s["state"] == "live" && s["session"] != live) next = s["session"];
    if (next.empty()) std::this_thread::sleep_for(100ms);
  }
  ASSERT_FALSE(next.empty());
  // The clip loops, and each pass is a new person (a new track): by the time --reset runs
  // on a loaded machine, `next` may already have given way to the one after it. So the
  // reset session is the one the command names, and the daemon must list it as discarded.
  const CommandResult reset = run_headcast("sessions " + address(d.port()) + " --reset");
  ASSERT_EQ(reset.exit_code, 0) << reset.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(reset.out, m, std::regex("reset (\\S+) \\(discarded\\)"))) << reset.out;
  const std::string reset_id = m[1];
  EXPECT_NE(reset_id, live) << "the finalised session cannot be reset";
  const CommandResult after = run_headcast("sessions " + address(d.port()) + " --json");
  bool discarded = false;
  const nlohmann::json listed = nlohmann::json::parse(after.out);
  for (const auto& s : listed["sessions"])
    if (s["session"] == reset_id) discarded = s["state"] == "discarded";
  EXPECT_TRUE(discarded) << "reset " << reset_id << ":\n" << reset.out << "\nlisted:\n" << after.out;
}

TEST(OperatorCli, WatchPrintsReadableLinesOrCompleteJson) {
  service::Daemon d(test_config());
  std::string text;
  ASSERT_EQ(run_command("timeout 60 '" HEADCAST_TEST_BINARY_DIR "/client/headcast' watch " +
                            address(d.port()) + " --out '" + scratch_dir() +
                            "/operator_watch' --exit-when-finished --no-rig",
                        text),
            0)
      << text;
  std::istringstream in(text);
  int lines = 0;
  for (std::string line; std::getline(in, line); ++lines) {
    EXPECT_EQ(line.find("\":"), std::string::npos) << "a bare JSON fragment: " << line;
    EXPECT_EQ(line[0], '[') << line;
  }
  EXPECT_GT(lines, 2);
  EXPECT_NE(text.find(" mesh "), std::string::npos) << text;
  EXPECT_NE(text.find("latency_ms "), std::string::npos) << text;
  EXPECT_NE(text.find("state FINISHED"), std::string::npos) << text;
}

// A subscriber that joins after a version was made is sent it first: that first mesh
// carries age_ms (how old it is), not latency_ms, which only delivered-live versions have.
TEST(OperatorCli, ALateSubscribersFirstMeshIsNotCountedAsLatency) {
  service::DaemonConfig c = test_config();
  c.gone_timeout_s = 30;  // the session stays live while we join late
  service::Daemon d(c);
  RecordingSubscriber early(d.port());
  bool meshed = false;
  for (int i = 0; i < 600 && !meshed; ++i) {
    for (const auto& e : early.events()) meshed = meshed || e.kind == v1::AvatarUpdate::kMesh;
    if (!meshed) std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(meshed);  // so the version we are sent first was ready before we joined
  std::string text;
  run_command("timeout 20 '" HEADCAST_TEST_BINARY_DIR "/client/headcast' watch " +
                  address(d.port()) + " --out '" + scratch_dir() +
                  "/operator_late' --json --skip-texture",
              text);
  std::istringstream in(text);
  nlohmann::json first_mesh;
  for (std::string line; std::getline(in, line) && first_mesh.is_null();) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j["event"] == "mesh") first_mesh = j;
  }
  ASSERT_FALSE(first_mesh.is_null()) << text;
  EXPECT_TRUE(first_mesh.contains("age_ms")) << first_mesh;
  EXPECT_FALSE(first_mesh.contains("latency_ms")) << first_mesh;
  EXPECT_GE(first_mesh["age_ms"].get<double>(), 0.0) << first_mesh;
  early.cancel();
  early.finish();
}

}  // namespace
}  // namespace headcast::e2e
