// The person-facing guidance (service/guidance.h) and the fields the browser pages read
// (SessionStatus.guidance*, Pose.landmarks_px / frame size / tracked time), against what
// the slots mean: the LEFT slot (yaw ~ -30) needs the head turned to its right.
#include <gtest/gtest.h>

#include "service/guidance.h"
#include "service/session_messages.h"

namespace headcast::service {
namespace {

TEST(Guidance, FollowsTheSlotsInOrder) {
  EXPECT_EQ(guidance_for({false, false, false}, false).arrow, GuidanceArrow::kLookAtCamera);
  const Guidance right = guidance_for({true, false, false}, false);
  EXPECT_EQ(right.arrow, GuidanceArrow::kTurnRight);
  EXPECT_EQ(right.text, "turn your head slowly to your right");
  EXPECT_EQ(guidance_for({true, true, false}, false).arrow, GuidanceArrow::kTurnLeft);
  EXPECT_EQ(guidance_for({true, true, true}, false).arrow, GuidanceArrow::kHoldStill);
  EXPECT_EQ(guidance_for({true, false, false}, true).text, "your avatar is ready");
}

TEST(Guidance, StatusesAndPosesCarryWhatThePagesDraw) {
  SessionView v;
  v.id = "s";
  v.slots[0].filled = v.slots[1].filled = true;
  v1::SessionStatus s;
  fill_status(v, &s);
  EXPECT_EQ(s.guidance_arrow(), v1::TURN_LEFT);
  EXPECT_EQ(s.guidance(), "turn your head slowly to your left");
  v.state = SessionState::kFinished;
  fill_status(v, &s);
  EXPECT_EQ(s.guidance_arrow(), v1::DONE);

  PoseSample p;
  p.image = cv::Mat(48, 64, CV_8UC3);
  p.landmarks_px = {1.5f, 2.5f};
  p.tracked_unix_us = 123;
  v1::Pose m;
  fill_pose(p, &m);
  EXPECT_EQ(m.frame_width(), 64u);
  EXPECT_EQ(m.frame_height(), 48u);
  ASSERT_EQ(m.landmarks_px_size(), 2);
  EXPECT_EQ(m.landmarks_px(1), 2.5f);
  EXPECT_EQ(m.tracked_unix_us(), 123);
  EXPECT_TRUE(m.frame_jpeg().empty()) << "gRPC's WatchPose never carries the frame";
}

}  // namespace
}  // namespace headcast::service
