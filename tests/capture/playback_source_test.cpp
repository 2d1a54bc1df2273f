// file: and images: sources: pacing, skipping, looping, end of stream.
#include <chrono>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "capture/frame_source.h"
#include "test_support.h"

namespace headcast::capture {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

class Playback : public ::testing::Test {
 protected:
  void SetUp() override { testing::write_test_video(clip_, 30, 30); }  // 1 s at 30 fps
  testing::TempDir dir_;
  std::string clip_ = dir_.file("clip.avi");
};

TEST_F(Playback, RealtimePlaysAtTheClipsFrameRate) {
  auto src = open_frame_source("file:" + clip_ + "?realtime=1");
  Frame f;
  ASSERT_TRUE(src->read(f, 1s));
  const auto first = Clock::now();
  EXPECT_EQ(f.sequence, 0u);
  uint64_t delivered = 1, last = 0;
  while (src->read(f, 1s)) {
    EXPECT_GT(f.sequence, last);
    EXPECT_EQ(testing::read_code(f.bgr), f.sequence);
    EXPECT_EQ(f.timestamp_us, static_cast<int64_t>(f.sequence * 1000000 / 30));  // media time
    last = f.sequence;
    ++delivered;
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - first).count();
  EXPECT_TRUE(src->finished());
  EXPECT_EQ(last, 29u);
  EXPECT_GE(delivered, 25u);  // a descheduled test may see a frame or two skipped, as a camera would
  // 29 frame intervals = 0.967 s, within +-20%.
  EXPECT_GT(elapsed, 0.967 * 0.8);
  EXPECT_LT(elapsed, 0.967 * 1.2);
}

TEST_F(Playback, AsFastAsPossibleWithoutRealtime) {
  auto src = open_frame_source(clip_ + "?realtime=0");
  const auto start = Clock::now();
  Frame f;
  for (uint32_t i = 0; i < 30; ++i) {
    ASSERT_TRUE(src->read(f, 1s));
    EXPECT_EQ(f.sequence, i);  // every frame, none skipped
    EXPECT_EQ(testing::read_code(f.bgr), i);
  }
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 0.5);
  EXPECT_FALSE(src->read(f, 1s));
  EXPECT_TRUE(src->finished());
  EXPECT_FALSE(src->read(f, 1s));  // stays finished, returns at once
  EXPECT_EQ(src->stats().delivered, 30u);
  EXPECT_EQ(src->stats().dropped_stale, 0u);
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
  auto src = open_frame_source("file:" + clip_);  // realtime is the default
  Frame f;
  ASSERT_TRUE(src->read(f, 1s));
  std::this_thread::sleep_for(300ms);
  ASSERT_TRUE(src->read(f, 1s));
  EXPECT_GE(f.sequence, 8u);
  EXPECT_LE(f.sequence, 14u);
  EXPECT_EQ(testing::read_code(f.bgr), f.sequence);
  EXPECT_GE(src->stats().dropped_stale, 7u);
}

TEST_F(Playback, TimesOutBeforeTheNextFrameIsDue) {
  auto src = open_frame_source("file:" + clip_ + "?fps=5");  // override: 200 ms per frame
  Frame f;
  ASSERT_TRUE(src->read(f, 1s));
  EXPECT_FALSE(src->read(f, 50ms));
  EXPECT_EQ(src->stats().timeouts, 1u);
  ASSERT_TRUE(src->read(f, 1s));
  EXPECT_EQ(f.sequence, 1u);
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
  auto src = open_frame_source("images:" + dir.path() + "?fps=20&loop=1");
  Frame f, first;
  ASSERT_TRUE(src->read(first, 1s));
  const auto start = Clock::now();
  uint64_t last = first.sequence;
  for (int i = 0; i < 9; ++i) {
    ASSERT_TRUE(src->read(f, 1s));
    // A loaded machine may skip a still (a live camera would too); what was delivered
    // must match its place on the timeline.
    EXPECT_GT(f.sequence, last);
    EXPECT_EQ(testing::read_code(f.bgr), f.sequence % 3);
    EXPECT_EQ(f.timestamp_us, static_cast<int64_t>(f.sequence) * 50000);
    last = f.sequence;
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  const double expected = static_cast<double>(last - first.sequence) * 0.05;
  EXPECT_GT(elapsed, expected * 0.8);
  EXPECT_LT(elapsed, expected * 1.2 + 0.05);
  EXPECT_FALSE(src->finished());
}

}  // namespace
}  // namespace headcast::capture
