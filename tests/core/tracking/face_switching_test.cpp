// Which face the tracker follows, and when it lets go: it stays with the large central
// face when a smaller one appears, re-detects when the face jumps (a cut), and goes back
// to searching when the face leaves.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/common/error.h"
#include "core/tracking/face_box.h"
#include "tests/core/tracking/tracking_support.h"

namespace headcast {
namespace {

using testing::ict_model;

SubjectSetup subject_at(double dx, double dy, double distance_cm, uint64_t seed) {
  SubjectSetup s;
  s.image_offset = {dx, dy};
  s.distance_cm = distance_cm;
  s.identity_seed = seed;
  return s;
}

// The head turns a little so that the frames differ as in a video.
HeadRotation gentle(int i) { return {10 * std::sin(i * 0.2), 3 * std::sin(i * 0.13), 0}; }

TEST(FaceSwitching, StaysWithTheLargeCentralFaceWhenASmallerOneAppears) {
  const SyntheticSubject main_face(ict_model(), subject_at(-40, 0, 50, 4242));
  // ~105 px tall against ~165: still well above HOG's 80 px, so the detector sees it.
  const SyntheticSubject other(ict_model(), subject_at(215, -90, 85, 7));
  int detect_calls = 0;
  FaceTracker tracker = testing::make_tracker({}, &detect_calls);
  bool saw_other = false;
  for (int i = 0; i < 70; ++i) {
    const HeadRender a = main_face.render(gentle(i));
    cv::Mat frame = a.image;
    if (i >= 10) {
      const HeadRender b = other.render({-15, 0, 0});
      frame = testing::composite(a.image, b.image, other.setup().background);
      if (i == 10) {
        // The second face really is there for the detector to find.
        testing::SharedDetector probe;
        saw_other = probe.detect(frame).size() == 2;
      }
    }
    const TrackedFace t = tracker.track(frame, i * 66'667, i);
    ASSERT_TRUE(t.found) << "frame " << i;
    EXPECT_EQ(t.track_id, 1u) << "frame " << i;
    EXPECT_GT(iou(t.landmarks.box, testing::points_box(a.landmarks)), 0.5) << "frame " << i;
    EXPECT_LT(testing::mean_point_error(t.landmarks.points, a.landmarks), 12) << "frame " << i;
  }
  EXPECT_TRUE(saw_other) << "the test's second face is not detectable: the test proves nothing";
  // The safety-net detections (frames 30, 60) saw both faces and kept the tracked one.
  EXPECT_GE(tracker.stats().reanchored, 2u);
  EXPECT_EQ(tracker.stats().lost, 0u);
}

TEST(FaceSwitching, PicksTheLargerCentralFaceWhenBothAreThereFromTheStart) {
  const SyntheticSubject main_face(ict_model(), subject_at(30, 10, 50, 4242));
  const SyntheticSubject other(ict_model(), subject_at(-215, -90, 85, 7));
  FaceTracker tracker = testing::make_tracker();
  const HeadRender a = main_face.render({});
  const cv::Mat frame =
      testing::composite(a.image, other.render({}).image, other.setup().background);
  const TrackedFace t = tracker.track(frame, 0, 0);
  ASSERT_TRUE(t.found);
  EXPECT_TRUE(t.detected);
  EXPECT_GT(iou(t.landmarks.box, testing::points_box(a.landmarks)), 0.5);
}

TEST(FaceSwitching, ReDetectsWhenTheFaceJumps) {
  // A cut: the same head 300 px further right. The tracker's box then covers bare wall,
  // where the shape predictor still returns a face-shaped fit; only the appearance check
  // can tell, and the detector must find the face at its new place on that very frame.
  const SyntheticSubject left(ict_model(), subject_at(-150, 0, 55, 4242));
  const SyntheticSubject right(ict_model(), subject_at(150, 0, 55, 4242));
  int detect_calls = 0;
  FaceTracker tracker = testing::make_tracker({}, &detect_calls);
  for (int i = 0; i < 24; ++i) {
    const HeadRender r = (i < 12 ? left : right).render(gentle(i));
    const int calls_before = detect_calls;
    const TrackedFace t = tracker.track(r.image, i * 66'667, i);
    ASSERT_TRUE(t.found) << "frame " << i;
    EXPECT_LT(testing::mean_point_error(t.landmarks.points, r.landmarks), 12) << "frame " << i;
    if (i == 12) {
      EXPECT_TRUE(t.detected);
      EXPECT_EQ(detect_calls, calls_before + 1);
      EXPECT_EQ(t.track_id, 2u) << "the cut should start a new track";
    }
    if (i > 0 && i != 12) {
      EXPECT_FALSE(t.detected) << "frame " << i << ": needless detection";
    }
  }
  EXPECT_EQ(tracker.stats().lost, 1u);
}

TEST(FaceSwitching, SearchesWhenTheFaceLeavesAndFindsItAgain) {
  const SyntheticSubject subject(ict_model(), SubjectSetup{});
  const cv::Mat wall(480, 640, CV_8UC3, cv::Scalar(120, 110, 90));
  FaceTracker tracker = testing::make_tracker();
  for (int i = 0; i < 5; ++i)
    ASSERT_TRUE(tracker.track(subject.render(gentle(i)).image, i, i).found);
  const TrackedFace gone = tracker.track(wall, 5, 5);
  EXPECT_FALSE(gone.found);
  EXPECT_EQ(gone.state, TrackingState::kSearching);
  const TrackedFace still_gone = tracker.track(wall, 6, 6);
  EXPECT_FALSE(still_gone.found);
  EXPECT_TRUE(still_gone.detected);  // searching means detecting on every frame
  const TrackedFace back = tracker.track(subject.render({}).image, 7, 7);
  EXPECT_TRUE(back.found);
  EXPECT_EQ(back.state, TrackingState::kTracking);
  EXPECT_EQ(back.track_id, 2u);
}

TEST(FaceSwitching, ALongSearchDetectsOnEveryThirdFrameAndStillFindsTheFace) {
  const SyntheticSubject subject(ict_model(), SubjectSetup{});
  const cv::Mat wall(480, 640, CV_8UC3, cv::Scalar(120, 110, 90));
  FaceTracker tracker = testing::make_tracker();
  ASSERT_EQ(tracker.params().search_full_rate, 15);
  ASSERT_EQ(tracker.params().search_stride, 3);
  // An empty view from the start: frames 1-15 of the search detect, then 18, 21, 24, ...
  std::vector<int> detected;
  for (int n = 1; n <= 25; ++n) {
    const TrackedFace t = tracker.track(wall, n, n);
    EXPECT_FALSE(t.found);
    EXPECT_EQ(t.state, TrackingState::kSearching);
    if (t.detected) detected.push_back(n);
  }
  std::vector<int> expected;
  for (int n = 1; n <= 15; ++n) expected.push_back(n);
  for (int n : {18, 21, 24}) expected.push_back(n);
  EXPECT_EQ(detected, expected);
  EXPECT_EQ(tracker.stats().detections, 18u);
  EXPECT_EQ(tracker.stats().searches_skipped, 7u);
  // The subject walks in on frame 26 (a skipped one): found on 27, the next detection.
  const cv::Mat face = subject.render({}).image;
  EXPECT_FALSE(tracker.track(face, 26, 26).found);
  const TrackedFace found = tracker.track(face, 27, 27);
  EXPECT_TRUE(found.found);
  EXPECT_TRUE(found.detected);
  // Lost again: a fresh search detects on every frame at first.
  for (int n = 28; n <= 30; ++n) EXPECT_FALSE(tracker.track(wall, n, n).found);
  EXPECT_EQ(tracker.stats().detections, 19u + 3u);
}

TEST(FaceTracker, RejectsBadFramesWithAnError) {
  FaceTracker tracker = testing::make_tracker();
  EXPECT_THROW(tracker.track(cv::Mat(), 0, 0), Error);
  EXPECT_THROW(tracker.track(cv::Mat(48, 64, CV_32FC3, cv::Scalar(0)), 0, 0), Error);
  EXPECT_THROW(FaceTracker(nullptr, testing::neutral_points()), Error);
  // A tiny frame is no error: there is just no face in it.
  EXPECT_FALSE(tracker.track(cv::Mat(8, 8, CV_8UC3, cv::Scalar(0)), 0, 0).found);
}

}  // namespace
}  // namespace headcast
