// The One-Euro filter and the detector-box model, on their own.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/tracking/face_box.h"
#include "core/tracking/one_euro_filter.h"
#include "tests/core/tracking/tracking_support.h"

namespace headcast {
namespace {

TEST(OneEuroFilter, QuietsJitterButFollowsMotion) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 1.0);
  OneEuroFilter still, moving;
  double still_err = 0, raw_err = 0, lag = 0;
  for (int i = 0; i < 300; ++i) {
    const double t = i / 30.0;
    const double n = noise(rng);
    still_err += std::abs(still.filter(n, t));
    raw_err += std::abs(n);
    // A head turning at 30 deg/s.
    const double truth = 30 * t;
    if (i > 30) lag = std::max(lag, truth - moving.filter(truth, t));
    else moving.filter(truth, t);
  }
  EXPECT_LT(still_err, 0.5 * raw_err);  // jitter at least halved on a still head
  EXPECT_LT(lag, 2.0);                  // and under 2 degrees behind a fast turn
  // Repeated timestamps change nothing.
  OneEuroFilter f;
  EXPECT_DOUBLE_EQ(f.filter(5, 1.0), 5);
  EXPECT_DOUBLE_EQ(f.filter(9, 1.0), 5);
}

TEST(PoseSmoother, KeepsTheRotationMatrixConsistentWithTheAngles) {
  PoseSmoother s;
  HeadPose p;
  p.yaw_deg = 20;
  p.pitch_deg = -5;
  p.roll_deg = 3;
  const HeadPose out = s.smooth(p, 0);
  EXPECT_DOUBLE_EQ(out.yaw_deg, 20);
  const HeadRotation r = head_rotation_from_matrix(frontal_camera_from_model().transpose() *
                                                   out.camera_from_model);
  EXPECT_NEAR(r.yaw_deg, 20, 1e-9);
  EXPECT_NEAR(r.pitch_deg, -5, 1e-9);
  EXPECT_NEAR(r.roll_deg, 3, 1e-9);
}

TEST(FaceBoxModel, PredictsTheDetectorsBoxFromThePointsAndLearnsFromDetections) {
  // A render's detection: the model's box must land close to the detector's own, for a
  // frontal and a turned head (where the points' bounding box shifts but the detector's
  // box does not).
  const SyntheticSubject subject(testing::ict_model(), SubjectSetup{});
  testing::SharedDetector detector;
  FaceBoxModel model(testing::neutral_points());
  const PoseIntrinsics k = PoseIntrinsics::for_image({640, 480});
  for (double yaw : {0.0, 35.0, -35.0}) {
    const HeadRender r = subject.render({yaw, 0, 0});
    const auto faces = detector.detect(r.image);
    ASSERT_EQ(faces.size(), 1u);
    const FaceLandmarks& f = faces[0];
    const HeadPose pose = estimate_head_pose(f.points, testing::neutral_points(), k, JawHandling::kAllPoints);
    const cv::Rect2f predicted = model.box(f.points, &pose, k.fx);
    EXPECT_GT(iou(predicted, f.box), 0.8) << "yaw " << yaw;
    EXPECT_LT(iou(testing::points_box(f.points), f.box), iou(predicted, f.box)) << "yaw " << yaw;
    // Without a pose the points' extent stands in, still roughly right.
    EXPECT_GT(iou(model.box(f.points, nullptr, k.fx), f.box), 0.6) << "yaw " << yaw;
  }
  // Calibration pulls the scale towards what the detections say, within bounds.
  const HeadRender r = subject.render({});
  const FaceLandmarks f = detector.detect(r.image).at(0);
  const HeadPose pose = estimate_head_pose(f.points, testing::neutral_points(), k, JawHandling::kAllPoints);
  cv::Rect2f big = f.box;
  big.width *= 3;
  big.height *= 3;
  for (int i = 0; i < 20; ++i) model.calibrate(big, f.points, pose, k.fx);
  // Clamped: each step moves a fraction of the way towards at most 1.25x the default.
  EXPECT_NEAR(model.current().scale_cm, 1.25 * FaceBoxParams{}.scale_cm, 0.01);
  EXPECT_LE(model.current().scale_cm, 1.25 * FaceBoxParams{}.scale_cm);
  model.reset();
  EXPECT_DOUBLE_EQ(model.current().scale_cm, FaceBoxParams{}.scale_cm);
}

}  // namespace
}  // namespace headcast
