// Daemons of their own: authentication, PushFrames limits, session control, and the
// headcastd binary's SIGTERM handling.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "tests/e2e/e2e_support.h"

namespace headcast::e2e {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// Polls `done` every 20 ms until it holds or `timeout` passes (a generous deadline: the
// condition is the synchronisation, never the time).
template <typename Condition>
bool eventually(Condition done, std::chrono::seconds timeout = 30s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(20ms);
  }
  return true;
}

grpc::StatusCode stats_code(int port, const std::string& authorization) {
  grpc::ClientContext ctx;
  if (!authorization.empty()) ctx.AddMetadata("authorization", authorization);
  v1::Stats s;
  return stub(port)->GetStats(&ctx, {}, &s).error_code();
}

TEST(Auth, AWrongOrMissingTokenIsRefusedWithUnauthenticated) {
  const std::string token_file = scratch_dir() + "/token";
  std::ofstream(token_file) << "s3cret-token\n";
  service::DaemonConfig c = test_config();
  c.token_file = token_file;
  service::Daemon d(c);
  EXPECT_EQ(stats_code(d.port(), ""), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(stats_code(d.port(), "Bearer wrong"), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(stats_code(d.port(), "s3cret-token"), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(stats_code(d.port(), "Bearer s3cret-token"), grpc::StatusCode::OK);
  // Streams too.
  RecordingSubscriber anonymous(d.port());
  EXPECT_EQ(anonymous.finish().error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(anonymous.events().empty());
  RecordingSubscriber authorised(d.port(), 0ms, "s3cret-token");
  EXPECT_FALSE(authorised.wait_for_complete_session(30s).empty());
}

// Every one of the service's eight calls goes through the same check: none of them can be
// reached without the token (and with it, a call gets through).
TEST(Auth, EveryCallOfTheServiceRefusesAMissingToken) {
  const std::string token_file = scratch_dir() + "/token-every-call";
  std::ofstream(token_file) << "s3cret-token\n";
  service::DaemonConfig c = test_config();
  c.token_file = token_file;
  service::Daemon d(c);
  auto s = stub(d.port());
  auto context = [] {
    auto ctx = std::make_unique<grpc::ClientContext>();
    ctx->set_deadline(std::chrono::system_clock::now() + 30s);
    return ctx;
  };
  {
    auto ctx = context();
    v1::Stats out;
    EXPECT_EQ(s->GetStats(ctx.get(), {}, &out).error_code(), grpc::StatusCode::UNAUTHENTICATED)
        << "GetStats";
  }
  {
    auto ctx = context();
    v1::ListSessionsResponse out;
    EXPECT_EQ(s->ListSessions(ctx.get(), {}, &out).error_code(), grpc::StatusCode::UNAUTHENTICATED)
        << "ListSessions";
  }
  {
    auto ctx = context();
    v1::SessionInfo out;
    EXPECT_EQ(s->ResetSession(ctx.get(), {}, &out).error_code(), grpc::StatusCode::UNAUTHENTICATED)
        << "ResetSession";
  }
  {
    auto ctx = context();
    v1::SessionInfo out;
    EXPECT_EQ(s->FinaliseSession(ctx.get(), {}, &out).error_code(),
              grpc::StatusCode::UNAUTHENTICATED)
        << "FinaliseSession";
  }
  {
    auto ctx = context();
    auto reader = s->Subscribe(ctx.get(), {});
    v1::AvatarUpdate u;
    EXPECT_FALSE(reader->Read(&u)) << "Subscribe sent an update";
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::UNAUTHENTICATED) << "Subscribe";
  }
  {
    auto ctx = context();
    auto reader = s->GetAvatar(ctx.get(), {});
    v1::AvatarChunk chunk;
    EXPECT_FALSE(reader->Read(&chunk)) << "GetAvatar sent a chunk";
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::UNAUTHENTICATED) << "GetAvatar";
  }
  {
    auto ctx = context();
    auto reader = s->WatchPose(ctx.get(), {});
    v1::Pose pose;
    EXPECT_FALSE(reader->Read(&pose)) << "WatchPose sent a pose";
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::UNAUTHENTICATED) << "WatchPose";
  }
  {
    auto ctx = context();
    auto stream = s->PushFrames(ctx.get());
    stream->WritesDone();
    v1::FrameAck ack;
    EXPECT_FALSE(stream->Read(&ack)) << "PushFrames sent an ack";
    EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::UNAUTHENTICATED) << "PushFrames";
  }
  auto ctx = context();
  ctx->AddMetadata("authorization", "Bearer s3cret-token");
  v1::ListSessionsResponse sessions;
  EXPECT_EQ(s->ListSessions(ctx.get(), {}, &sessions).error_code(), grpc::StatusCode::OK);
}

TEST(Tls, ServesOverTlsWithTheGivenCertificate) {
  const std::string dir = scratch_dir() + "/tls";
  std::filesystem::create_directories(dir);
  std::string out;
  ASSERT_EQ(run_command("openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost "
                        "-addext subjectAltName=DNS:localhost,IP:127.0.0.1 -keyout '" +
                            dir + "/key.pem' -out '" + dir + "/cert.pem' 2>&1",
                        out),
            0)
      << "openssl (Debian's openssl package) makes the test certificate: " << out;
  service::DaemonConfig c = test_config();
  c.tls_cert = dir + "/cert.pem";
  c.tls_key = dir + "/key.pem";
  service::Daemon d(c);
  std::ifstream in(c.tls_cert);
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs.assign(std::istreambuf_iterator<char>(in), {});
  grpc::ChannelArguments args;
  args.SetSslTargetNameOverride("localhost");
  auto secure = v1::Headcast::NewStub(grpc::CreateCustomChannel(address(d.port()), grpc::SslCredentials(ssl), args));
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 10s);
  v1::Stats s;
  EXPECT_TRUE(secure->GetStats(&ctx, {}, &s).ok());
  // A plaintext client cannot talk to it.
  grpc::ClientContext plain_ctx;
  plain_ctx.set_deadline(std::chrono::system_clock::now() + 2s);
  EXPECT_FALSE(stub(d.port())->GetStats(&plain_ctx, {}, &s).ok());
}

std::string jpeg_of(const cv::Mat& m) {
  std::vector<uint8_t> b;
  cv::imencode(".jpg", m, b, {cv::IMWRITE_JPEG_QUALITY, 90});
  return {b.begin(), b.end()};
}

TEST(PushFrames, OversizedAndMalformedFramesAreRefusedInBandAndTheStreamGoesOn) {
  service::DaemonConfig c = test_config();
  c.max_push_frame_bytes = 200 * 1024;
  c.max_push_fps = 1000;  // this test pushes back to back
  service::Daemon d(c);

  cv::VideoCapture clip(head_turn_clip());
  cv::Mat frontal;
  ASSERT_TRUE(clip.read(frontal));
  const std::string good = jpeg_of(frontal);
  ASSERT_LT(good.size(), c.max_push_frame_bytes);
  cv::Mat noise(1400, 1400, CV_8UC3);
  cv::randu(noise, 0, 255);
  const std::string huge = jpeg_of(noise);  // incompressible: ~1.5 MB
  ASSERT_GT(huge.size(), c.max_push_frame_bytes);
  std::string broken = good.substr(0, 200);  // a JPEG header and nothing else
  const std::string garbage = "this is not a JPEG at all";

  grpc::ClientContext ctx;
  auto stream = stub(d.port())->PushFrames(&ctx);
  const std::vector<std::pair<std::string, int>> plan = {
      {good, 0}, {huge, grpc::StatusCode::RESOURCE_EXHAUSTED}, {broken, grpc::StatusCode::INVALID_ARGUMENT},
      {garbage, grpc::StatusCode::INVALID_ARGUMENT}, {good, 0}};
  for (size_t i = 0; i < plan.size(); ++i) {
    v1::PushedFrame f;
    f.set_jpeg(plan[i].first);
    f.set_sequence(i + 1);
    ASSERT_TRUE(stream->Write(f));
    v1::FrameAck ack;
    ASSERT_TRUE(stream->Read(&ack)) << "the stream must go on after frame " << i;
    EXPECT_EQ(ack.sequence(), i + 1);
    EXPECT_EQ(ack.code(), plan[i].second) << "frame " << i << ": " << ack.message();
  }
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
  grpc::ClientContext sctx;
  v1::Stats s;
  ASSERT_TRUE(stub(d.port())->GetStats(&sctx, {}, &s).ok());
  EXPECT_EQ(s.frames_pushed(), 2u);
  EXPECT_EQ(s.frames_rejected(), 3u);
}

TEST(PushFrames, FramesFasterThanTheRateLimitAreRefused) {
  service::DaemonConfig c = test_config();
  c.max_push_fps = 5;
  service::Daemon d(c);
  cv::Mat grey(240, 320, CV_8UC3, cv::Scalar(128, 128, 128));
  const std::string jpeg = jpeg_of(grey);
  grpc::ClientContext ctx;
  auto stream = stub(d.port())->PushFrames(&ctx);
  int ok = 0, refused = 0;
  for (int i = 0; i < 10; ++i) {  // back to back: far above 5 fps
    v1::PushedFrame f;
    f.set_jpeg(jpeg);
    f.set_sequence(i);
    ASSERT_TRUE(stream->Write(f));
    v1::FrameAck ack;
    ASSERT_TRUE(stream->Read(&ack));
    (ack.code() == 0 ? ok : refused)++;
    if (ack.code() != 0) {
      EXPECT_EQ(ack.code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    }
  }
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
  EXPECT_GE(ok, 1);
  EXPECT_GE(refused, 5);
}

// `headcast push` plays the clip into PushFrames at its frame rate, as a phone would, and
// the daemon reconstructs the person from the pushed frames.
TEST(PushCommand, PlaysAVideoIntoTheDaemon) {
  service::DaemonConfig c = test_config();
  c.source = "images:" + scratch_dir() + "/no_camera?loop=1";  // a camera that never has a frame
  std::filesystem::create_directories(scratch_dir() + "/no_camera");
  cv::imwrite(scratch_dir() + "/no_camera/wall.png", cv::Mat(480, 640, CV_8UC3, cv::Scalar(120, 110, 90)));
  service::Daemon d(c);
  RecordingSubscriber sub(d.port());
  std::string out;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run_command("'" + std::string(HEADCAST_TEST_BINARY_DIR) + "/client/headcast' push '" + head_turn_clip() +
                            "' --to " + address(d.port()) + " 2>&1",
                        out),
            0)
      << out;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(out.find("pushed 18 frames: 18 accepted, 0 refused"), std::string::npos) << out;
  // Only a lower bound, which load cannot break (the pacing sleeps never end early): a
  // push that ignored the frame rate would take a fraction of a second.
  EXPECT_GT(seconds, 1.2) << "18 frames at 10 fps take >= 1.7 s: played at the video's rate";
  EXPECT_TRUE(eventually([&] {
    for (const auto& e : sub.events())
      if (e.kind == v1::AvatarUpdate::kMesh) return true;
    return false;
  })) << "the pushed person was reconstructed";
}

TEST(SessionControl, FinaliseWritesTheAvatarAndResetDiscards) {
  service::DaemonConfig c = test_config();
  c.gone_timeout_s = 30;  // only the RPCs end sessions here
  c.out_dir = scratch_dir() + "/control_out";
  service::Daemon d(c);
  RecordingSubscriber sub(d.port());
  // Wait for a first mesh.
  std::string id;
  ASSERT_TRUE(eventually([&] {
    for (const auto& e : sub.events())
      if (e.kind == v1::AvatarUpdate::kMesh) id = e.session;
    return !id.empty();
  }));
  grpc::ClientContext fctx;
  v1::SessionInfo info;
  ASSERT_TRUE(stub(d.port())->FinaliseSession(&fctx, {}, &info).ok());
  EXPECT_EQ(info.session_id(), id);
  EXPECT_TRUE(eventually([&] { return fs::exists(c.out_dir + "/" + id + ".glb"); }));
  // The face is still there: a new session starts (wait until the subscriber hears of
  // it); reset discards it.
  EXPECT_TRUE(eventually([&] {
    for (const auto& e : sub.events())
      if (e.session != id) return true;
    return false;
  })) << "no new session after the finalised one";
  grpc::ClientContext rctx;
  v1::SessionInfo reset;
  ASSERT_TRUE(stub(d.port())->ResetSession(&rctx, {}, &reset).ok());
  EXPECT_NE(reset.session_id(), id);
  EXPECT_EQ(reset.state(), v1::DISCARDED);
  v1::ListSessionsResponse list;
  const auto listed = [&](const std::string& session, int state) {
    for (const auto& s : list.sessions())
      if (s.session_id() == session) return s.state() == state;
    return false;
  };
  eventually([&] {
    grpc::ClientContext lctx;
    list.Clear();
    return stub(d.port())->ListSessions(&lctx, {}, &list).ok() && listed(id, v1::FINISHED) &&
           listed(reset.session_id(), v1::DISCARDED);
  });
  bool saw_finished = false, saw_discarded = false;
  for (const auto& s : list.sessions()) {
    if (s.session_id() == id) saw_finished = s.state() == v1::FINISHED && !s.glb_path().empty();
    if (s.session_id() == reset.session_id()) saw_discarded = s.state() == v1::DISCARDED;
  }
  EXPECT_TRUE(saw_finished);
  EXPECT_TRUE(saw_discarded);
}

// The real binary: flags, a config file, logs, and SIGTERM writing the live session.
TEST(Headcastd, SigtermFinishesTheLiveSessionWritesItsAvatarAndExits) {
  const std::string out = scratch_dir() + "/sigterm_out", log = scratch_dir() + "/headcastd.log";
  const std::string config = scratch_dir() + "/headcastd.json";
  std::ofstream(config) << "{\"gone_timeout_s\": 30, \"out_dir\": \"" << out << "\"}";
  const std::string bin = std::string(HEADCAST_TEST_BINARY_DIR) + "/service/headcastd";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    freopen(log.c_str(), "w", stderr);
    freopen((log + ".out").c_str(), "w", stdout);
    const std::string source = "file:" + head_turn_clip() + "?realtime=1&loop=1";
    execl(bin.c_str(), bin.c_str(), "--config", config.c_str(), "--source", source.c_str(), "--listen",
          "127.0.0.1:0", "--db", small_db_path().c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until the log says a first mesh was made.
  const bool meshed = eventually([&] {
    std::ifstream in(log);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    return text.find("first mesh") != std::string::npos;
  }, 60s);
  ASSERT_TRUE(meshed) << "headcastd made no mesh; see " << log;
  kill(pid, SIGTERM);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  std::vector<fs::path> glbs;
  for (const auto& e : fs::directory_iterator(out)) glbs.push_back(e.path());
  ASSERT_EQ(glbs.size(), 1u);
  std::string vlog;
  EXPECT_EQ(gltf_validator_errors(glbs[0].string(), vlog), 0) << vlog;
}

}  // namespace
}  // namespace headcast::e2e
