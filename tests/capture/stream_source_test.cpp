// http:// (MJPEG) and rtsp:// sources against the local test servers: frames arrive, the
// newest one wins, and a dropped connection is re-established.
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "capture/frame_source.h"
#include "test_servers.h"
#include "test_support.h"

namespace headcast::capture {
namespace {

using namespace std::chrono_literals;

template <typename Server>
void delivers_frames_in_order() {
  Server server;
  auto src = open_frame_source(server.url());
  Frame f;
  ASSERT_TRUE(src->read(f, 10s)) << src->last_error();
  EXPECT_EQ(f.bgr.size(), cv::Size(320, 240));
  uint32_t last = testing::read_code(f.bgr);
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(src->read(f, 2s)) << src->last_error();
    const uint32_t code = testing::read_code(f.bgr);
    EXPECT_GT(code, last);
    last = code;
    const cv::Vec3b p = f.bgr.at<cv::Vec3b>(180, 160);  // the frames' fill colour
    EXPECT_NEAR(p[0], 30, 20);
    EXPECT_NEAR(p[1], 90, 20);
    EXPECT_NEAR(p[2], 210, 20);
  }
  EXPECT_EQ(src->last_error(), "");
  EXPECT_THAT(src->describe(), ::testing::HasSubstr("320x240"));
}

template <typename Server>
void slow_consumer_gets_the_newest_frame() {
  Server server;
  auto src = open_frame_source(server.url());
  Frame f;
  ASSERT_TRUE(src->read(f, 10s)) << src->last_error();
  const uint32_t first = testing::read_code(f.bgr);
  const uint64_t stale0 = src->stats().dropped_stale;  // frames that came before the first read
  // The consumer is away while the worker receives 6 more frames: 5 of them are replaced
  // by newer ones before anyone reads them (an event count to wait for, not a sleep).
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (src->stats().dropped_stale < stale0 + 5 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(5ms);
  ASSERT_GE(src->stats().dropped_stale, stale0 + 5);
  ASSERT_TRUE(src->read(f, 2s));
  // The newest frame received, not the next one after `first`.
  const uint32_t code = testing::read_code(f.bgr);
  EXPECT_GE(code, first + 6);
  EXPECT_LT(code, static_cast<uint32_t>(server.frames_sent()));
}

template <typename Server>
void reconnects_when_the_server_drops_the_connection() {
  Server server;
  auto src = open_frame_source(server.url());
  Frame f;
  ASSERT_TRUE(src->read(f, 10s)) << src->last_error();
  server.drop_after(5);
  const auto deadline = std::chrono::steady_clock::now() + 15s;
  while (src->stats().reconnects == 0 && std::chrono::steady_clock::now() < deadline) src->read(f, 200ms);
  EXPECT_EQ(src->stats().reconnects, 1u);
  EXPECT_GE(server.connections(), 2);
  const uint64_t before = f.sequence;
  ASSERT_TRUE(src->read(f, 10s)) << src->last_error();
  EXPECT_GT(f.sequence, before);
  EXPECT_EQ(f.bgr.size(), cv::Size(320, 240));
}

using testing::MjpegHttpServer;
using testing::RtspJpegServer;

TEST(HttpMjpeg, DeliversFramesInOrder) { delivers_frames_in_order<MjpegHttpServer>(); }
TEST(HttpMjpeg, SlowConsumerGetsTheNewestFrame) { slow_consumer_gets_the_newest_frame<MjpegHttpServer>(); }
TEST(HttpMjpeg, ReconnectsWhenTheServerDrops) { reconnects_when_the_server_drops_the_connection<MjpegHttpServer>(); }
TEST(Rtsp, DeliversFramesInOrder) { delivers_frames_in_order<RtspJpegServer>(); }
TEST(Rtsp, SlowConsumerGetsTheNewestFrame) { slow_consumer_gets_the_newest_frame<RtspJpegServer>(); }
TEST(Rtsp, ReconnectsWhenTheServerDrops) { reconnects_when_the_server_drops_the_connection<RtspJpegServer>(); }

TEST(HttpMjpeg, UnreachableServerIsRetriedWithoutThrowing) {
  auto src = open_frame_source("http://127.0.0.1:1/video");  // nothing listens on port 1
  Frame f;
  EXPECT_FALSE(src->read(f, 500ms));
  EXPECT_THAT(src->last_error(), ::testing::HasSubstr("cannot connect to http://127.0.0.1:1/video"));
  EXPECT_FALSE(src->finished());
}

}  // namespace
}  // namespace headcast::capture
