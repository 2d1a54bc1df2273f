// PushFrames' rate limit on an injected clock: a token bucket of push_burst_frames(max_fps)
// (a quarter second's worth, at least 2) at max_fps. Frames below the rate on average pass even when they bunch up; a client above
// the rate gets only the rate (plus the burst) through.
#include "service/push_frame_filter.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

namespace headcast::service {
namespace {

using Clock = PushFrameFilter::Clock;
using std::chrono::milliseconds;

v1::PushedFrame grey_frame() {
  std::vector<uint8_t> jpeg;
  cv::imencode(".jpg", cv::Mat(48, 64, CV_8UC3, cv::Scalar(128, 128, 128)), jpeg);
  v1::PushedFrame f;
  f.set_jpeg(jpeg.data(), jpeg.size());
  return f;
}

class RateLimit : public ::testing::Test {
 protected:
  PushFrameLimits limits() {
    PushFrameLimits l;
    l.max_fps = 5;
    return l;
  }
  bool offer(PushFrameFilter& filter, Clock::time_point at) {
    capture::Frame out;
    v1::FrameAck ack;
    const bool ok = filter.check(frame_, at, out, ack);
    if (!ok) {
      EXPECT_EQ(ack.code(), 8) << "RESOURCE_EXHAUSTED";
      EXPECT_NE(ack.message().find("rate limit of 5"), std::string::npos) << ack.message();
    }
    return ok;
  }
  capture::DecodeCounts counts_;
  v1::PushedFrame frame_ = grey_frame();
  Clock::time_point t0_ = Clock::time_point{} + std::chrono::hours(1);
};

TEST_F(RateLimit, ABurstOfTwoPassesAndTheThirdAtOnceIsRefused) {
  PushFrameFilter filter(limits(), &counts_);
  EXPECT_TRUE(offer(filter, t0_));
  EXPECT_TRUE(offer(filter, t0_));
  EXPECT_FALSE(offer(filter, t0_));
  EXPECT_FALSE(offer(filter, t0_ + milliseconds(150)));  // 0.75 of a frame earned so far
  EXPECT_TRUE(offer(filter, t0_ + milliseconds(250)));   // 1.25: one more
}

TEST_F(RateLimit, FramesBelowTheRateWithJitterAllPass) {
  // 4 fps on average (250 ms), each frame up to 100 ms early or late in turn: two frames
  // 50 ms apart happen, which a minimum interval of 200 ms would refuse.
  PushFrameFilter filter(limits(), &counts_);
  for (int i = 0; i < 40; ++i) {
    const int jitter = (i % 2 == 0) ? 100 : -100;
    EXPECT_TRUE(offer(filter, t0_ + milliseconds(250 * i + jitter))) << "frame " << i;
  }
}

TEST_F(RateLimit, AClientAboveTheRateGetsTheRateThrough) {
  // 20 fps for 4 s against 5 fps: 2 (the burst) + 4 s x 5 fps = 22, give or take one.
  PushFrameFilter filter(limits(), &counts_);
  int accepted = 0;
  for (int i = 0; i <= 80; ++i) accepted += offer(filter, t0_ + milliseconds(50 * i));
  EXPECT_GE(accepted, 21);
  EXPECT_LE(accepted, 22);
}

TEST(RateLimitBurst, IsAQuarterSecondsWorthAndAtLeastTwo) {
  EXPECT_DOUBLE_EQ(push_burst_frames(5), 2.0);
  EXPECT_DOUBLE_EQ(push_burst_frames(60), 15.0);
}

TEST(RateLimitBurst, AStalledReaderGetsTheQueuedFramesOfAPhoneBelowTheRate) {
  // 10 fps into a 60 fps limit; the handler stalls 1 s and then reads the 10 queued frames
  // at once: all accepted (a burst of 2 refused 8 of them in a CI run).
  PushFrameLimits l;
  l.max_fps = 60;
  capture::DecodeCounts counts;
  PushFrameFilter filter(l, &counts);
  const v1::PushedFrame f = grey_frame();
  const Clock::time_point t0 = Clock::time_point{} + std::chrono::hours(1);
  capture::Frame out;
  v1::FrameAck ack;
  EXPECT_TRUE(filter.check(f, t0, out, ack));
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(filter.check(f, t0 + milliseconds(1000), out, ack)) << i;
}

TEST_F(RateLimit, RefusedFramesDoNotSpendTheBudget) {
  PushFrameFilter filter(limits(), &counts_);
  EXPECT_TRUE(offer(filter, t0_));
  EXPECT_TRUE(offer(filter, t0_));
  for (int i = 1; i < 10; ++i) EXPECT_FALSE(offer(filter, t0_ + milliseconds(10 * i)));
  EXPECT_TRUE(offer(filter, t0_ + milliseconds(200)));  // one frame earned in 200 ms
}

}  // namespace
}  // namespace headcast::service
