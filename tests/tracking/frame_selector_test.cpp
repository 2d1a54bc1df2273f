// The frame selector's score, one factor at a time, on a frame of the synthetic subject
// with one thing changed.
#include "core/tracking/frame_selector.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/tracking/face_box.h"
#include "tests/tracking/tracking_support.h"

namespace headcast {
namespace {

constexpr int64_t kFrameUs = 66'667;

struct Sample {
  cv::Mat image;
  TrackedFace face;
};

// A frontal frame and a tracking result for it: the render's exact points and the pose
// solved from them, so that these tests need no detector and each factor is what the
// test makes it.
const Sample& frontal() {
  static const Sample s = [] {
    const SyntheticSubject subject(testing::ict_model(), SubjectSetup{});
    const HeadRender r = subject.render({});
    Sample out;
    out.image = r.image;
    TrackedFace& f = out.face;
    f.state = TrackingState::kTracking;
    f.found = true;
    f.track_id = 1;
    f.fit_quality = 1;
    f.landmarks.points = r.landmarks;
    f.landmarks.box = FaceBoxModel(testing::neutral_points())
                          .box(r.landmarks, nullptr, subject.focal_px());
    f.pose = estimate_head_pose(r.landmarks, testing::neutral_points(),
                                PoseIntrinsics::for_image(r.image.size()), JawHandling::kAllPoints);
    f.smoothed_pose = f.pose;
    return out;
  }();
  return s;
}

// The same face at frame i: consecutive timestamps, so stability is measured (and is 1
// for identical points).
TrackedFace at(int i, TrackedFace f = frontal().face) {
  f.timestamp_us = i * kFrameUs;
  f.sequence = uint64_t(i);
  return f;
}

TrackedFace with_yaw(double yaw, TrackedFace f = frontal().face) {
  f.pose.yaw_deg = yaw;
  return f;
}

// Upper lids onto the lower ones: what dlib reports for a blink.
TrackedFace eyes_closed(TrackedFace f = frontal().face) {
  auto& p = f.landmarks.points;
  for (int o : {36, 42}) {
    p[o + 1] = p[o + 5] + cv::Point2f(0, -1);
    p[o + 2] = p[o + 4] + cv::Point2f(0, -1);
  }
  return f;
}

bool same_image(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF) == 0; }

TEST(FrameSelector, TheTestFrameIsAGoodFrontalCandidate) {
  const Sample& s = frontal();
  ASSERT_TRUE(s.face.found);
  ASSERT_NEAR(s.face.pose.yaw_deg, 0, 3);
  FrameSelector sel;
  const FrameFactors f = sel.factors(s.image, s.face, Slot::kFrontal);
  for (double v : {f.pose, f.pitch, f.roll, f.sharpness, f.size, f.eyes, f.stability}) {
    EXPECT_GE(v, 0);
    EXPECT_LE(v, 1);
  }
  EXPECT_GT(f.pose, 0.8);
  EXPECT_GT(f.eyes, 0.9);
  EXPECT_GT(f.size, 0.9);
  EXPECT_DOUBLE_EQ(f.stability, 0.5);  // no previous frame yet
  EXPECT_DOUBLE_EQ(FrameSelector::score(f),
                   f.pose * f.pitch * f.roll * f.sharpness * f.size * f.eyes * f.stability);
}

TEST(FrameSelector, ASharperFrameBeatsABlurredOneAtTheSamePose) {
  const Sample& s = frontal();
  cv::Mat blurred;
  cv::GaussianBlur(s.image, blurred, {0, 0}, 2.0);
  FrameSelector sel;
  EXPECT_GT(sel.factors(s.image, s.face, Slot::kFrontal).sharpness,
            1.5 * sel.factors(blurred, s.face, Slot::kFrontal).sharpness);

  // Blurred first, then sharp: the sharp frame takes the slot.
  sel.offer(blurred, at(0));
  ASSERT_EQ(sel.offer(blurred, at(1)).size(), 1u);
  const std::vector<SelectedFrame> events = sel.offer(s.image, at(2));
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].slot, Slot::kFrontal);
  EXPECT_EQ(events[0].sequence, 2u);
  ASSERT_TRUE(sel.best(Slot::kFrontal));
  EXPECT_TRUE(same_image(sel.best(Slot::kFrontal)->image, s.image));

  // Sharp first: a blurred frame never replaces it.
  FrameSelector sel2;
  sel2.offer(s.image, at(0));
  sel2.offer(s.image, at(1));
  EXPECT_TRUE(sel2.offer(blurred, at(2)).empty());
  EXPECT_EQ(sel2.best(Slot::kFrontal)->sequence, 1u);
}

TEST(FrameSelector, APoseCloserToTheTargetWins) {
  const Sample& s = frontal();
  FrameSelector sel;
  sel.offer(s.image, at(0, with_yaw(5)));
  sel.offer(s.image, at(1, with_yaw(5)));
  ASSERT_EQ(sel.offer(s.image, at(2, with_yaw(1))).size(), 1u);
  EXPECT_EQ(sel.best(Slot::kFrontal)->sequence, 2u);
  EXPECT_TRUE(sel.offer(s.image, at(3, with_yaw(-4))).empty());
  EXPECT_EQ(sel.best(Slot::kFrontal)->sequence, 2u);

  // The side slots take side views: -30 is left, +30 right, 12 is no slot's.
  FrameSelector sides;
  const auto left = sides.offer(s.image, at(0, with_yaw(-29)));
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left[0].slot, Slot::kLeft);
  const auto right = sides.offer(s.image, at(1, with_yaw(31)));
  ASSERT_EQ(right.size(), 1u);
  EXPECT_EQ(right[0].slot, Slot::kRight);
  EXPECT_TRUE(sides.offer(s.image, at(2, with_yaw(12))).empty());
  EXPECT_FALSE(sides.best(Slot::kFrontal));
  EXPECT_FALSE(sides.complete());
  sides.offer(s.image, at(3, with_yaw(0)));
  EXPECT_TRUE(sides.complete());
}

TEST(FrameSelector, EyesClosedLoses) {
  const Sample& s = frontal();
  FrameSelector sel;
  EXPECT_LT(sel.factors(s.image, eyes_closed(), Slot::kFrontal).eyes, 0.1);
  // Open eyes kept: the blink never replaces them.
  sel.offer(s.image, at(0));
  sel.offer(s.image, at(1));
  EXPECT_TRUE(sel.offer(s.image, at(2, eyes_closed())).empty());
  EXPECT_EQ(sel.best(Slot::kFrontal)->sequence, 1u);
  // A blink first: the open eyes take over.
  FrameSelector sel2;
  sel2.offer(s.image, at(0, eyes_closed()));
  sel2.offer(s.image, at(1, eyes_closed()));
  EXPECT_EQ(sel2.offer(s.image, at(2)).size(), 1u);
  EXPECT_EQ(sel2.best(Slot::kFrontal)->sequence, 2u);
}

TEST(FrameSelector, AMovingFaceLosesToAStillOne) {
  const Sample& s = frontal();
  auto shifted = [](TrackedFace f, float dx) {
    for (auto& p : f.landmarks.points) p.x += dx;
    return f;
  };
  FrameSelector sel;
  sel.offer(s.image, at(0));
  const double still = sel.factors(s.image, at(1), Slot::kFrontal).stability;
  // 10 px per frame at 15 fps on a ~165 px face: ~0.9 face heights per second.
  const double moving = sel.factors(s.image, at(1, shifted(frontal().face, 10)), Slot::kFrontal).stability;
  EXPECT_GT(still, 0.95);
  EXPECT_LT(moving, 0.4);
  // A gap (dropped frames, another track) makes the speed unknown: 0.5.
  EXPECT_DOUBLE_EQ(sel.factors(s.image, at(10), Slot::kFrontal).stability, 0.5);
  TrackedFace other_track = at(1);
  other_track.track_id += 1;
  EXPECT_DOUBLE_EQ(sel.factors(s.image, other_track, Slot::kFrontal).stability, 0.5);
}

TEST(FrameSelector, IgnoresFramesWithoutAGoodFit) {
  const Sample& s = frontal();
  FrameSelector sel;
  TrackedFace poor = at(0);
  poor.fit_quality = 0.2;
  EXPECT_TRUE(sel.offer(s.image, poor).empty());
  TrackedFace none;
  EXPECT_TRUE(sel.offer(s.image, none).empty());
  EXPECT_FALSE(sel.best(Slot::kFrontal));
}

TEST(FrameSelector, ResetForgetsAndParamsAreChecked) {
  const Sample& s = frontal();
  FrameSelector sel;
  sel.offer(s.image, at(0));
  ASSERT_TRUE(sel.best(Slot::kFrontal));
  // The kept image is a copy: changing the caller's frame does not change it.
  cv::Mat frame = s.image.clone();
  FrameSelector copy_check;
  copy_check.offer(frame, at(0));
  frame.setTo(0);
  EXPECT_TRUE(same_image(copy_check.best(Slot::kFrontal)->image, s.image));
  sel.reset();
  EXPECT_FALSE(sel.best(Slot::kFrontal));

  SelectorParams bad;
  bad.tolerance_deg = 0;
  EXPECT_THROW(FrameSelector{bad}, Error);
  SelectorParams custom;
  custom.target_yaw_deg = {0, -20, 20};
  custom.tolerance_deg = 3;
  FrameSelector narrow(custom);
  EXPECT_TRUE(narrow.offer(s.image, at(0, with_yaw(-25))).empty());
  EXPECT_EQ(narrow.offer(s.image, at(1, with_yaw(-21))).size(), 1u);
}

}  // namespace
}  // namespace headcast
