// The frame selector's score, one factor at a time, on a frame of the synthetic subject
// with one thing changed.
#include "core/tracking/frame_selector.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/tracking/face_box.h"
#include "core/tracking/frame_quality.h"
#include "tests/core/tracking/tracking_support.h"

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
    f.landmarks.box =
        FaceBoxModel(testing::neutral_points()).box(r.landmarks, nullptr, subject.focal_px());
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

// Inner lips apart by `gap` times the mouth's inner width, as dlib reports an open mouth.
TrackedFace mouth_open(double gap, TrackedFace f = frontal().face) {
  auto& p = f.landmarks.points;
  const float width = static_cast<float>(cv::norm(p[60] - p[64]));
  const cv::Point2f mid = 0.5f * (p[60] + p[64]);
  for (int k = 0; k < 3; ++k) {
    const float x = p[61 + k].x;
    p[61 + k] = cv::Point2f(x, mid.y - 0.5f * static_cast<float>(gap) * width);  // upper
    p[67 - k] = cv::Point2f(x, mid.y + 0.5f * static_cast<float>(gap) * width);  // lower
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
  for (double v : {f.pose, f.pitch, f.roll, f.sharpness, f.size, f.eyes, f.mouth, f.stability}) {
    EXPECT_GE(v, 0);
    EXPECT_LE(v, 1);
  }
  EXPECT_GT(f.pose, 0.8);
  EXPECT_GT(f.eyes, 0.9);
  EXPECT_GT(f.mouth, 0.9);  // the render's mouth is closed
  EXPECT_GT(f.size, 0.9);
  EXPECT_DOUBLE_EQ(f.stability, 0.5);  // no previous frame yet
  EXPECT_DOUBLE_EQ(FrameSelector::score(f), f.pose * f.pitch * f.roll * f.sharpness * f.size *
                                                f.eyes * f.mouth * f.stability);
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

TrackedFace with_pitch_roll(double pitch, double roll, TrackedFace f = frontal().face) {
  f.pose.pitch_deg = pitch;
  f.pose.roll_deg = roll;
  return f;
}

// The same face at `factor` of its size about the nose tip (what a step back does to the
// points), with its box.
TrackedFace scaled(double factor, TrackedFace f = frontal().face) {
  const cv::Point2f c = f.landmarks.points[30];
  for (auto& p : f.landmarks.points) p = c + (p - c) * float(factor);
  f.landmarks.box = cv::Rect2f(c + (f.landmarks.box.tl() - c) * float(factor),
                               f.landmarks.box.size() * float(factor));
  return f;
}

// Each factor against a value worked out by hand from the documented formula (not from
// the selector's own functions): pitch 15 of limit 25 gives 1 - 0.6^2 = 0.64, roll 21 of
// limit 35 gives 1 - 0.6^2 = 0.64, pitch -20 gives 1 - 0.8^2 = 0.36.
TEST(FrameSelector, PitchAndRollFactorsFollowTheDocumentedBell) {
  const Sample& s = frontal();
  FrameSelector sel;
  const double clean_pitch = sel.factors(s.image, with_pitch_roll(0, 0), Slot::kFrontal).pitch;
  EXPECT_DOUBLE_EQ(clean_pitch, 1.0);
  EXPECT_NEAR(sel.factors(s.image, with_pitch_roll(15, 0), Slot::kFrontal).pitch, 0.64, 1e-9);
  EXPECT_NEAR(sel.factors(s.image, with_pitch_roll(-20, 0), Slot::kFrontal).pitch, 0.36, 1e-9);
  EXPECT_NEAR(sel.factors(s.image, with_pitch_roll(0, 21), Slot::kFrontal).roll, 0.64, 1e-9);
  EXPECT_NEAR(sel.factors(s.image, with_pitch_roll(0, -21), Slot::kFrontal).roll, 0.64, 1e-9);
  EXPECT_DOUBLE_EQ(sel.factors(s.image, with_pitch_roll(30, 40), Slot::kFrontal).pitch, 0.0);
  EXPECT_DOUBLE_EQ(sel.factors(s.image, with_pitch_roll(30, 40), Slot::kFrontal).roll, 0.0);
}

// A pitched, rolled, blurred or small face at the same yaw must lose to the clean one,
// whichever comes first.
TEST(FrameSelector, PitchedRolledBlurredOrSmallFacesLoseToACleanOne) {
  const Sample& s = frontal();
  cv::Mat blurred;
  cv::GaussianBlur(s.image, blurred, {0, 0}, 2.0);
  struct Bad {
    const char* what;
    cv::Mat image;
    TrackedFace face;
  };
  const Bad bad[] = {{"pitched 15", s.image, with_pitch_roll(15, 0)},
                     {"pitched -12", s.image, with_pitch_roll(-12, 0)},
                     {"rolled 20", s.image, with_pitch_roll(0, 20)},
                     {"rolled -20", s.image, with_pitch_roll(0, -20)},
                     {"blurred", blurred, s.face},
                     {"small (0.5x)", s.image, scaled(0.5)}};
  for (const Bad& b : bad) {
    SCOPED_TRACE(b.what);
    FrameSelector probe;
    const double clean = FrameSelector::score(probe.factors(s.image, s.face, Slot::kFrontal));
    const double worse = FrameSelector::score(probe.factors(b.image, b.face, Slot::kFrontal));
    EXPECT_LT(worse, 0.8 * clean);
    // The bad frame first (held still): the clean one replaces it once it is still too
    // (the switch itself moves the points, which the stability factor sees).
    FrameSelector first_bad;
    first_bad.offer(b.image, at(0, b.face));
    ASSERT_EQ(first_bad.offer(b.image, at(1, b.face)).size(), 1u);
    first_bad.offer(s.image, at(2));
    first_bad.offer(s.image, at(3));
    const SelectedFrame& kept = *first_bad.best(Slot::kFrontal);
    EXPECT_GE(kept.sequence, 2u);
    EXPECT_TRUE(same_image(kept.image, s.image));
    EXPECT_EQ(kept.landmarks.points, s.face.landmarks.points);
    EXPECT_EQ(kept.pose.pitch_deg, s.face.pose.pitch_deg);
    EXPECT_EQ(kept.pose.roll_deg, s.face.pose.roll_deg);
    // The clean frame first: the bad one never replaces it.
    FrameSelector first_clean;
    first_clean.offer(s.image, at(0));
    first_clean.offer(s.image, at(1));
    EXPECT_TRUE(first_clean.offer(b.image, at(2, b.face)).empty());
    EXPECT_TRUE(first_clean.offer(b.image, at(3, b.face)).empty());
    EXPECT_EQ(first_clean.best(Slot::kFrontal)->sequence, 1u);
  }
}

TEST(FrameSelector, SizeIsARampOfTheFaceHeight) {
  const Sample& s = frontal();
  FrameSelector sel;
  const double h = face_height(s.face.landmarks.points);
  ASSERT_GT(h, 160) << "the test face should be full size";
  EXPECT_DOUBLE_EQ(sel.factors(s.image, s.face, Slot::kFrontal).size, 1.0);
  // Scaled to 110 px: halfway up the ramp from 60 px (0) to 160 px (1).
  EXPECT_NEAR(sel.factors(s.image, scaled(110 / h), Slot::kFrontal).size, 0.5, 1e-3);
  EXPECT_DOUBLE_EQ(sel.factors(s.image, scaled(50 / h), Slot::kFrontal).size, 0.0);
}

// A still hold: the second frame takes the slot (stability measured: 1 instead of 0.5),
// then the same frame again is not better by the margin, so nothing is copied or reported.
TEST(FrameSelector, HoldingStillReportsNoNewFrames) {
  const Sample& s = frontal();
  FrameSelector sel;
  EXPECT_EQ(sel.offer(s.image, at(0)).size(), 1u);
  EXPECT_EQ(sel.offer(s.image, at(1)).size(), 1u);
  for (int i = 2; i < 6; ++i) EXPECT_TRUE(sel.offer(s.image, at(i)).empty()) << i;
  EXPECT_EQ(sel.best(Slot::kFrontal)->sequence, 1u);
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

TEST(FrameQuality, AspectRatiosOfHandPlacedEyesAndMouth) {
  std::array<cv::Point2f, 68> p{};
  // Both eyes 30 px wide with lids 9 and 6 px apart: EAR (9 + 6) / (2 * 30) = 0.25.
  for (int o : {36, 42}) {
    const float x0 = o == 36 ? 100.f : 200.f;
    p[o] = {x0, 100};
    p[o + 3] = {x0 + 30, 100};
    p[o + 1] = {x0 + 10, 95.5f};
    p[o + 5] = {x0 + 10, 104.5f};
    p[o + 2] = {x0 + 20, 97};
    p[o + 4] = {x0 + 20, 103};
  }
  EXPECT_NEAR(eye_aspect_ratio(p), 0.25, 1e-6);
  // Inner lips 40 px wide, gaps 8, 12, 10 px: MAR (8 + 12 + 10) / (3 * 40) = 0.25.
  p[60] = {130, 200};
  p[64] = {170, 200};
  const float gaps[3] = {8, 12, 10};
  for (int k = 0; k < 3; ++k) {
    p[61 + k] = {140.f + 10 * k, 200 - gaps[k] / 2};
    p[67 - k] = {140.f + 10 * k, 200 + gaps[k] / 2};
  }
  EXPECT_NEAR(mouth_aspect_ratio(p), 0.25, 1e-6);
  for (int k = 0; k < 3; ++k) p[67 - k] = p[61 + k];  // lips together
  EXPECT_NEAR(mouth_aspect_ratio(p), 0.0, 1e-6);
}

TEST(FrameSelector, AnOpenMouthLosesToAClosedOne) {
  const Sample& s = frontal();
  FrameSelector sel;
  const SelectorParams& p = sel.params();
  // The ramp's ends: closed (MAR at or below closed_mar) counts fully, wide open not at all.
  EXPECT_NEAR(sel.factors(s.image, mouth_open(p.closed_mar), Slot::kFrontal).mouth, 1.0, 1e-3);
  EXPECT_NEAR(sel.factors(s.image, mouth_open(p.open_mar + 0.05), Slot::kFrontal).mouth, 0.0, 1e-9);
  EXPECT_NEAR(
      sel.factors(s.image, mouth_open(0.5 * (p.closed_mar + p.open_mar)), Slot::kFrontal).mouth,
      0.5, 1e-3);
  // Kept closed mouth: speech never replaces it; an open mouth first is replaced.
  sel.offer(s.image, at(0));
  sel.offer(s.image, at(1));
  EXPECT_TRUE(sel.offer(s.image, at(2, mouth_open(0.25))).empty());
  EXPECT_EQ(sel.best(Slot::kFrontal)->sequence, 1u);
  FrameSelector sel2;
  sel2.offer(s.image, at(0, mouth_open(0.3)));
  sel2.offer(s.image, at(1, mouth_open(0.3)));
  EXPECT_EQ(sel2.offer(s.image, at(2)).size(), 1u);
  EXPECT_EQ(sel2.best(Slot::kFrontal)->sequence, 2u);
  EXPECT_GT(sel2.best(Slot::kFrontal)->factors.mouth, 0.9);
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
  const double moving =
      sel.factors(s.image, at(1, shifted(frontal().face, 10)), Slot::kFrontal).stability;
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
