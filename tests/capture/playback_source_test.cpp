// file: and images: sources: pacing, skipping, looping, end of stream. Pacing is checked
// against a manual clock (exact times, whatever the machine's load); one test runs the
// real steady clock and checks only what sleep_until guarantees (never early).
#include <chrono>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "capture/frame_source.h"
#include "capture/media_readers.h"
#include "capture/playback_source.h"
#include "test_support.h"

namespace headcast::capture {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// Time stands still until the source sleeps (then it jumps to the wake-up time) or the
// test advances it.
class ManualClock : public PacingClock {
 public:
  time_point now() override { return now_; }
  void sleep_until(time_point t) override {
    ++sleeps_;
    if (t > now_) now_ = t;
  }
  void advance(std::chrono::nanoseconds d) { now_ += d; }
  std::chrono::nanoseconds since_start() const { return now_ - time_point{}; }
  int sleeps() const { return sleeps_; }

 private:
  time_point now_{};
  int sleeps_ = 0;
};

// 30 fps: a frame every 33 333 333 ns (PlaybackSource truncates the period to whole ns).
constexpr std::chrono::nanoseconds kPeriod30(33'333'333);

class Playback : public ::testing::Test {
 protected:
  void SetUp() override { testing::write_test_video(clip_, 30, 30); }  // 1 s at 30 fps
  testing::TempDir dir_;
  std::string clip_ = dir_.file("clip.avi");
};

TEST_F(Playback, RealtimePlaysAtTheClipsFrameRate) {
  auto clock = std::make_shared<ManualClock>();
  PlaybackSource src(std::make_unique<VideoFileReader>(clip_), PlaybackOptions{}, clock);
  Frame f;
  for (uint32_t i = 0; i < 30; ++i) {
    ASSERT_TRUE(src.read(f, 1s)) << i;
    EXPECT_EQ(f.sequence, i);  // a consumer that keeps up gets every frame
    EXPECT_EQ(testing::read_code(f.bgr), i);
    EXPECT_EQ(f.timestamp_us, static_cast<int64_t>(i * 1000000 / 30));  // media time
    EXPECT_EQ(clock->since_start(), kPeriod30 * i) << "frame " << i << " is due at i / 30 s, not before";
  }
  EXPECT_FALSE(src.read(f, 1s));
  EXPECT_TRUE(src.finished());
  EXPECT_EQ(src.stats().delivered, 30u);
  EXPECT_EQ(src.stats().dropped_stale, 0u);
}

// The same on the real clock: sleep_until never wakes early, so the clip cannot take less
// than its 29 frame intervals (a loaded machine only makes it longer; no upper bound).
TEST_F(Playback, RealtimeOnTheSteadyClockIsNeverEarly) {
  auto src = open_frame_source("file:" + clip_ + "?realtime=1");
  Frame f;
  const auto first = Clock::now();  // the source's clock starts during the first read
  ASSERT_TRUE(src->read(f, 1s));
  uint64_t last = 0;
  while (src->read(f, 1s)) {
    EXPECT_GT(f.sequence, last);
    EXPECT_EQ(testing::read_code(f.bgr), f.sequence);
    EXPECT_EQ(f.timestamp_us, static_cast<int64_t>(f.sequence * 1000000 / 30));
    last = f.sequence;
  }
  EXPECT_TRUE(src->finished());
  EXPECT_EQ(last, 29u);
  EXPECT_GE(Clock::now() - first, kPeriod30 * 29);
}

TEST_F(Playback, AsFastAsPossibleWithoutRealtime) {
  auto clock = std::make_shared<ManualClock>();
  PlaybackOptions o;
  o.realtime = false;
  PlaybackSource src(std::make_unique<VideoFileReader>(clip_), o, clock);
  Frame f;
  for (uint32_t i = 0; i < 30; ++i) {
    ASSERT_TRUE(src.read(f, 1s));
    EXPECT_EQ(f.sequence, i);  // every frame, none skipped
    EXPECT_EQ(testing::read_code(f.bgr), i);
  }
  EXPECT_EQ(clock->sleeps(), 0) << "without realtime the source never waits";
  EXPECT_FALSE(src.read(f, 1s));
  EXPECT_TRUE(src.finished());
  EXPECT_FALSE(src.read(f, 1s));  // stays finished, returns at once
  EXPECT_EQ(clock->sleeps(), 0);
  EXPECT_EQ(src.stats().delivered, 30u);
  EXPECT_EQ(src.stats().dropped_stale, 0u);
}

TEST_F(Playback, LoopRestartsAndKeepsTimeMonotonic) {
  auto src = open_frame_source("file:" + clip_ + "?realtime=0&loop=1");
  Frame f;
  int64_t last_ts = -1;
  for (uint32_t i = 0; i < 75; ++i) {
    ASSERT_TRUE(src->read(f, 1s)) << i;
    EXPECT_EQ(f.sequence, i);
    EXPECT_EQ(testing::read_code(f.bgr), i % 30);
    EXPECT_GT(f.timestamp_us, last_ts);
    last_ts = f.timestamp_us;
  }
  EXPECT_FALSE(src->finished());
}

TEST_F(Playback, SlowConsumerGetsTheNewestFrame) {
  auto clock = std::make_shared<ManualClock>();
  PlaybackSource src(std::make_unique<VideoFileReader>(clip_), PlaybackOptions{}, clock);  // realtime
  Frame f;
  ASSERT_TRUE(src.read(f, 1s));
  EXPECT_EQ(f.sequence, 0u);
  clock->advance(300ms);  // the consumer was busy: 300 ms = 9.000000009 frame periods
  ASSERT_TRUE(src.read(f, 1s));
  EXPECT_EQ(f.sequence, 9u) << "the frame due last, not the next one in the file";
  EXPECT_EQ(testing::read_code(f.bgr), 9u);
  EXPECT_EQ(src.stats().dropped_stale, 8u);  // frames 1-8
  EXPECT_EQ(clock->since_start(), 300ms) << "frame 9 was already due: no wait";
  ASSERT_TRUE(src.read(f, 1s));
  EXPECT_EQ(f.sequence, 10u);
  EXPECT_EQ(clock->since_start(), kPeriod30 * 10);
}

TEST_F(Playback, TimesOutBeforeTheNextFrameIsDue) {
  auto clock = std::make_shared<ManualClock>();
  PlaybackSource src(std::make_unique<VideoFileReader>(clip_, 5), PlaybackOptions{}, clock);  // 200 ms per frame
  Frame f;
  ASSERT_TRUE(src.read(f, 1s));
  EXPECT_FALSE(src.read(f, 50ms));
  EXPECT_EQ(clock->since_start(), 50ms) << "waits out the whole timeout";
  EXPECT_EQ(src.stats().timeouts, 1u);
  ASSERT_TRUE(src.read(f, 1s));
  EXPECT_EQ(f.sequence, 1u);  // the frame decoded before the timeout was kept
  EXPECT_EQ(testing::read_code(f.bgr), 1u);
  EXPECT_EQ(clock->since_start(), 200ms);
  EXPECT_EQ(src.stats().dropped_stale, 0u);
}

void write_coded_image(const std::string& path, uint32_t code) {
  ASSERT_TRUE(cv::imwrite(path, testing::coded_frame(160, 120, code, cv::Scalar(200, 100, 50))));
}

TEST(Images, StillsInNameOrderAndUnreadableOnesCounted) {
  testing::TempDir dir;
  write_coded_image(dir.file("003.png"), 3);
  write_coded_image(dir.file("001.png"), 1);
  write_coded_image(dir.file("002.jpg"), 2);
  write_coded_image(dir.file("010.png"), 10);
  testing::write_file(dir.file("notes.txt"), "not an image, ignored");
  testing::write_file(dir.file("zz_broken.png"), "not really a png");
  auto src = open_frame_source("images:" + dir.path());
  EXPECT_NE(src->describe().find("5 images"), std::string::npos) << src->describe();
  Frame f;
  for (uint32_t code : {1u, 2u, 3u, 10u}) {
    ASSERT_TRUE(src->read(f, 1s));
    EXPECT_EQ(testing::read_code(f.bgr), code);
  }
  EXPECT_FALSE(src->read(f, 1s));
  EXPECT_TRUE(src->finished());
  EXPECT_EQ(src->stats().corrupt, 1u);
  EXPECT_EQ(src->stats().delivered, 4u);
}

TEST(Images, PacedAndLooping) {
  testing::TempDir dir;
  for (uint32_t i = 0; i < 3; ++i) write_coded_image(dir.file("f" + std::to_string(i) + ".png"), i);
  auto clock = std::make_shared<ManualClock>();
  PlaybackOptions o;  // what images:DIR?fps=20&loop=1 sets
  o.realtime = true;
  o.loop = true;
  PlaybackSource src(std::make_unique<ImageDirReader>(dir.path(), 20), o, clock);
  Frame f;
  for (uint32_t i = 0; i < 10; ++i) {
    ASSERT_TRUE(src.read(f, 1s)) << i;
    EXPECT_EQ(f.sequence, i);
    EXPECT_EQ(testing::read_code(f.bgr), i % 3);
    EXPECT_EQ(f.timestamp_us, static_cast<int64_t>(i) * 50000);
    EXPECT_EQ(clock->since_start(), 50ms * i);
  }
  EXPECT_FALSE(src.finished());
  EXPECT_EQ(src.stats().dropped_stale, 0u);
  // A consumer 120 ms late skips the stills whose successor is due, across the loop.
  clock->advance(120ms);  // now 570 ms: still 11 is the newest due
  ASSERT_TRUE(src.read(f, 1s));
  EXPECT_EQ(f.sequence, 11u);
  EXPECT_EQ(testing::read_code(f.bgr), 11u % 3);
  EXPECT_EQ(src.stats().dropped_stale, 1u);
}

TEST(Images, TheUriSetsPacingAndLooping) {
  testing::TempDir dir;
  for (uint32_t i = 0; i < 3; ++i) write_coded_image(dir.file("f" + std::to_string(i) + ".png"), i);
  auto src = open_frame_source("images:" + dir.path() + "?fps=20&loop=1");
  EXPECT_NE(src->describe().find("real time"), std::string::npos) << src->describe();
  EXPECT_NE(src->describe().find("looping"), std::string::npos) << src->describe();
  Frame f;
  for (uint32_t i = 0; i < 4; ++i) {
    ASSERT_TRUE(src->read(f, 1s));
    // A loaded machine may skip a still (a live camera would too); what was delivered
    // must match its place on the timeline.
    EXPECT_EQ(testing::read_code(f.bgr), f.sequence % 3);
    EXPECT_EQ(f.timestamp_us, static_cast<int64_t>(f.sequence) * 50000);
  }
  EXPECT_FALSE(src->finished());
}

}  // namespace
}  // namespace headcast::capture
