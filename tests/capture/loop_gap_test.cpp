// A looping recorded source with loop_gap: after each pass, that many seconds of black
// frames at the clip's rate and size (an empty room), then the clip again; media time and
// sequence numbers keep counting through the gap.
#include <gtest/gtest.h>

#include "capture/frame_source.h"
#include "core/common/error.h"
#include "test_support.h"

namespace headcast::capture {
namespace {

using namespace std::chrono_literals;

TEST(LoopGap, EachPassIsFollowedByBlackFramesForTheGap) {
  testing::TempDir dir;
  const std::string clip = dir.file("clip.avi");
  testing::write_test_video(clip, 10, 10);  // 1 s at 10 fps
  // realtime=0: every frame in order, no pacing, so the test waits on nothing.
  auto src = open_frame_source("file:" + clip + "?realtime=0&loop=1&loop_gap=2");
  Frame f;
  for (uint64_t pass = 0; pass < 2; ++pass) {
    const uint64_t first = pass * 30;  // 10 clip frames + 2 s x 10 fps of gap
    for (uint64_t i = 0; i < 10; ++i) {
      ASSERT_TRUE(src->read(f, 1s));
      EXPECT_EQ(f.sequence, first + i);
      EXPECT_EQ(testing::read_code(f.bgr), i) << "clip frame " << i << " of pass " << pass;
    }
    for (uint64_t i = 0; i < 20; ++i) {
      ASSERT_TRUE(src->read(f, 1s));
      EXPECT_EQ(f.sequence, first + 10 + i);
      EXPECT_EQ(f.bgr.size(), cv::Size(320, 240));
      EXPECT_EQ(f.bgr.type(), CV_8UC3);
      EXPECT_EQ(cv::countNonZero(f.bgr.reshape(1)), 0) << "gap frame " << i << " of pass " << pass;
      EXPECT_EQ(f.timestamp_us, static_cast<int64_t>(f.sequence) * 100000);
    }
  }
  EXPECT_FALSE(src->finished());
  EXPECT_NE(src->describe().find("20 empty frames"), std::string::npos) << src->describe();
}

TEST(LoopGap, NoGapByDefault) {
  testing::TempDir dir;
  const std::string clip = dir.file("clip.avi");
  testing::write_test_video(clip, 5, 10);
  auto src = open_frame_source("file:" + clip + "?realtime=0&loop=1");
  Frame f;
  for (uint64_t i = 0; i < 12; ++i) {
    ASSERT_TRUE(src->read(f, 1s));
    EXPECT_EQ(testing::read_code(f.bgr), i % 5);
  }
}

TEST(LoopGap, ABadGapIsAClearError) {
  testing::TempDir dir;
  const std::string clip = dir.file("clip.avi");
  testing::write_test_video(clip, 5, 10);
  EXPECT_THROW(open_frame_source("file:" + clip + "?loop=1&loop_gap=-1"), Error);
  EXPECT_THROW(open_frame_source("file:" + clip + "?loop=1&loop_gap=soon"), Error);
}

}  // namespace
}  // namespace headcast::capture
