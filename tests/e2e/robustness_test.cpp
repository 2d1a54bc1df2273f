// Issue 13's findings against a running daemon, each with the exact input that showed it:
// hostile frames on PushFrames, a 16 KiB session id, reflection without a flag, health
// following the camera, an --out-dir that cannot be written, exceptions in a pipeline thread.
#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <future>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "tests/capture/jpeg_craft.h"
#include "tests/e2e/e2e_support.h"

namespace headcast::e2e {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string jpeg_of(const cv::Mat& m) {
  std::vector<uint8_t> b;
  cv::imencode(".jpg", m, b, {cv::IMWRITE_JPEG_QUALITY, 90});
  return {b.begin(), b.end()};
}

cv::Mat first_frame() {
  cv::VideoCapture clip(head_turn_clip());
  cv::Mat f;
  clip.read(f);
  return f;
}

v1::Stats stats(int port) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 10s);
  v1::Stats s;
  EXPECT_TRUE(stub(port)->GetStats(&ctx, {}, &s).ok());
  return s;
}

// Waits (generously) until `done` holds; no fixed sleep decides anything.
template <typename F>
bool eventually(F&& done, std::chrono::seconds limit = 30s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(20ms);
  }
  return done();
}

TEST(HostileFrames,
     JpegsDeclaring40000And30000PixelsSquareAndATruncatedOneAreRefusedAndTheStreamGoesOn) {
  service::DaemonConfig c = test_config();
  c.max_push_fps = 1000;  // back to back
  service::Daemon d(c);
  const cv::Mat frame = first_frame();
  ASSERT_FALSE(frame.empty());
  const std::string good = jpeg_of(frame);
  const std::string huge = capture::testing::jpeg_declaring(40000, 40000);
  const std::string large = capture::testing::jpeg_declaring(30000, 30000);
  ASSERT_EQ(huge.size(), 156u);
  ASSERT_EQ(large.size(), 156u);
  const std::string truncated =
      good.substr(0, good.size() / 2);  // libjpeg would paint the rest grey

  grpc::ClientContext ctx;
  auto stream = stub(d.port())->PushFrames(&ctx);
  struct Step {
    std::string jpeg;
    int code;
    const char* says;
  };
  const std::vector<Step> plan = {{good, 0, ""},
                                  {huge, grpc::StatusCode::RESOURCE_EXHAUSTED, "40000x40000"},
                                  {large, grpc::StatusCode::RESOURCE_EXHAUSTED, "30000x30000"},
                                  {truncated, grpc::StatusCode::INVALID_ARGUMENT, "truncated"},
                                  {good, 0, ""}};
  for (size_t i = 0; i < plan.size(); ++i) {
    v1::PushedFrame f;
    f.set_jpeg(plan[i].jpeg);
    f.set_sequence(i + 1);
    ASSERT_TRUE(stream->Write(f));
    v1::FrameAck ack;
    ASSERT_TRUE(stream->Read(&ack)) << "the stream must go on after frame " << i;
    EXPECT_EQ(ack.sequence(), i + 1);
    EXPECT_EQ(ack.code(), plan[i].code) << "frame " << i << ": " << ack.message();
    EXPECT_NE(ack.message().find(plan[i].says), std::string::npos) << ack.message();
  }
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
  const v1::Stats s = stats(d.port());
  EXPECT_EQ(s.frames_pushed(), 2u);
  EXPECT_EQ(s.frames_rejected(), 3u);
  EXPECT_EQ(s.frames_refused_by_reason().at("push/too_large"), 2u);
  EXPECT_EQ(s.frames_refused_by_reason().at("push/corrupt"), 1u);
  EXPECT_EQ(s.exceptions_caught(), 0u) << "refused from the header, nothing thrown";
}

TEST(Requests, A16KibUnknownSessionIdIsNotFoundAndTheMessageQuotesAtMost64Characters) {
  service::Daemon d(test_config());
  const std::string id(16 * 1024, 'a');
  {
    grpc::ClientContext ctx;
    v1::GetAvatarRequest req;
    req.set_session_id(id);
    auto reader = stub(d.port())->GetAvatar(&ctx, req);
    v1::AvatarChunk chunk;
    EXPECT_FALSE(reader->Read(&chunk));
    const grpc::Status s = reader->Finish();
    EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND) << s.error_message().size();
    EXPECT_LT(s.error_message().size(), 200u);
    EXPECT_NE(s.error_message().find(std::string(64, 'a') + "..."), std::string::npos)
        << s.error_message();
    EXPECT_EQ(s.error_message().find(std::string(65, 'a')), std::string::npos);
  }
  {
    grpc::ClientContext ctx;
    v1::SubscribeRequest req;
    req.set_session_id(id);
    auto reader = stub(d.port())->Subscribe(&ctx, req);
    v1::AvatarUpdate u;
    EXPECT_FALSE(reader->Read(&u));
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::NOT_FOUND);
  }
  {
    grpc::ClientContext ctx;
    v1::GetAvatarRequest req;
    req.set_session_id(std::string("bad\n\x01id", 7));
    auto reader = stub(d.port())->GetAvatar(&ctx, req);
    v1::AvatarChunk chunk;
    EXPECT_FALSE(reader->Read(&chunk));
    const grpc::Status s = reader->Finish();
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find("\\x0A"), std::string::npos)
        << "control bytes are escaped: " << s.error_message();
  }
  EXPECT_EQ(stats(d.port()).requests_invalid(), 3u);
}

TEST(Requests, ACallWhoseDeadlinePassedIsNotServed) {
  service::Daemon d(test_config());
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() - 1s);
  v1::Stats s;
  EXPECT_EQ(stub(d.port())->GetStats(&ctx, {}, &s).error_code(),
            grpc::StatusCode::DEADLINE_EXCEEDED);
}

TEST(Requests, GetAvatarStreamsPerPeerAreLimited) {
  service::DaemonConfig c = test_config();
  c.max_get_avatar_per_peer = 1;
  c.max_push_streams_per_peer = 1;
  service::Daemon d(c);
  // Two PushFrames streams from one host: the second is refused, the first goes on.
  grpc::ClientContext a, b;
  auto first = stub(d.port())->PushFrames(&a);
  v1::PushedFrame f;
  f.set_jpeg(jpeg_of(first_frame()));
  ASSERT_TRUE(first->Write(f));
  v1::FrameAck ack;
  ASSERT_TRUE(first->Read(&ack));  // the first stream is open and being served
  auto second = stub(d.port())->PushFrames(&b);
  second->WritesDone();
  v1::FrameAck none;
  EXPECT_FALSE(second->Read(&none));
  EXPECT_EQ(second->Finish().error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  first->WritesDone();
  EXPECT_TRUE(first->Finish().ok());
  EXPECT_GE(stats(d.port()).streams_refused(), 1u);
}

// ServerReflectionInfo with one ServerReflectionRequest{list_services: ""} (field 7), by hand.
grpc::StatusCode reflection_code(int port) {
  grpc::GenericStub generic(grpc::CreateChannel(address(port), grpc::InsecureChannelCredentials()));
  const std::string req("\x3a\x00", 2);
  grpc::Slice slice(req);
  grpc::ByteBuffer request(&slice, 1), response;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 5s);
  std::promise<grpc::Status> done;
  generic.UnaryCall(&ctx, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo",
                    grpc::StubOptions(), &request, &response,
                    [&](grpc::Status s) { done.set_value(s); });
  return done.get_future().get().error_code();
}

TEST(Reflection, IsOffUnlessTheFlagAsksAndHealthAnswersWithoutAToken) {
  const std::string token_file = scratch_dir() + "/reflection_token";
  std::ofstream(token_file) << "tok\n";
  service::DaemonConfig c = test_config();
  c.token_file = token_file;
  {
    service::Daemon d(c);
    EXPECT_EQ(reflection_code(d.port()), grpc::StatusCode::UNIMPLEMENTED);
    EXPECT_TRUE(eventually([&] { return health_status(d.port(), "headcast.v1.Headcast") == 1; }))
        << "health answers load balancers without a token";
  }
  c.reflection = true;
  service::Daemon d(c);
  EXPECT_EQ(reflection_code(d.port()), grpc::StatusCode::OK);
}

TEST(Health, NotServingWhileNoFrameArrivesServingOnceFramesAreBack) {
  service::DaemonConfig c = test_config();
  // A clip without loop: once it ends, the camera is gone; a phone then brings frames back.
  c.source = "file:" + head_turn_clip() + "?realtime=0";
  c.max_push_fps = 1000;
  service::Daemon d(c);
  ASSERT_TRUE(eventually([&] { return health_status(d.port(), "") == 2; }, 60s))
      << "NOT_SERVING after the end";
  EXPECT_EQ(health_status(d.port(), "headcast.v1.Headcast"), 2);
  EXPECT_FALSE(stats(d.port()).camera_ok());
  EXPECT_GE(stats(d.port()).camera_losses(), 1u);
  grpc::ClientContext ctx;
  auto stream = stub(d.port())->PushFrames(&ctx);
  const std::string good = jpeg_of(first_frame());
  bool serving = false;
  for (int i = 0; i < 400 && !serving; ++i) {  // frames keep coming until health says SERVING
    v1::PushedFrame f;
    f.set_jpeg(good);
    f.set_sequence(i);
    ASSERT_TRUE(stream->Write(f));
    v1::FrameAck ack;
    ASSERT_TRUE(stream->Read(&ack));
    serving = health_status(d.port(), "") == 1;
  }
  EXPECT_TRUE(serving);
  EXPECT_TRUE(stats(d.port()).camera_ok());
  stream->WritesDone();
  stream->Finish();
}

TEST(OutDir, AnUnwritableOutDirIsCountedAndRetriedAndReconstructionGoesOn) {
  const std::string parent = scratch_dir() + "/blocked";
  service::DaemonConfig c = test_config();
  c.out_dir = parent + "/avatars";
  service::Daemon d(c);  // the folder is writable at start (the daemon checks that)
  // ... and then the disk goes away: a file where the folder should be (works even as root).
  fs::remove_all(parent);
  std::ofstream(parent) << "a file where the folder should be";
  RecordingSubscriber sub(d.port());
  const std::string first = sub.wait_for_complete_session(60s);
  ASSERT_FALSE(first.empty());
  ASSERT_TRUE(eventually([&] { return stats(d.port()).avatar_writes_failed() >= 1; }));
  // Reconstruction went on: the next session gets meshes too.
  const std::string next = [&] {
    std::string id;
    eventually(
        [&] {
          for (const auto& e : sub.events())
            if (e.kind == v1::AvatarUpdate::kMesh && e.session != first) id = e.session;
          return !id.empty();
        },
        60s);
    return id;
  }();
  EXPECT_FALSE(next.empty()) << "a full or read-only disk must not stop reconstruction";
  // The disk is fixed: the retry writes the waiting avatar.
  fs::remove(parent);
  EXPECT_TRUE(eventually([&] { return fs::exists(c.out_dir + "/" + first + ".glb"); }, 60s));
  EXPECT_GE(stats(d.port()).avatars_written(), 1u);
}

// A texture step that throws what no code expects (std::bad_alloc, an int) used to end
// the process; now the version is dropped, counted, and sessions go on.
TEST(Boundaries, AnExceptionInTheReconstructionThreadIsCaughtCountedAndTheDaemonGoesOn) {
  std::atomic<int> calls{0};
  AvatarTextureFn throwing = [&](const std::vector<float>&,
                                 const AvatarSlots&) -> std::optional<AvatarTextures> {
    if (++calls % 2 == 1) throw std::bad_alloc();
    throw 42;
  };
  service::Daemon d(test_config(), throwing);
  RecordingSubscriber sub(d.port());
  ASSERT_TRUE(eventually([&] { return stats(d.port()).exceptions_caught() >= 2; }, 60s));
  EXPECT_TRUE(eventually([&] { return stats(d.port()).sessions_finished() >= 2; }, 60s))
      << "sessions still end and start";
}

}  // namespace
}  // namespace headcast::e2e
