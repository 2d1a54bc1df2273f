// Head pose on synthetic landmarks: the ICT model's own landmark vertices projected by a
// camera at a known yaw/pitch/roll, so the only errors are the solver's and the noise.
#include "core/landmarks/head_pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>

#include "core/common/error.h"
#include "core/model/face_model.h"
#include "core/render/camera.h"

namespace headcast {
namespace {

const FaceModel& face_model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

const LandmarkModelPoints& model_points() {
  static const LandmarkModelPoints m = LandmarkModelPoints::from_model(face_model());
  return m;
}

// 640x480 with the default focal length (= width, 53.13 deg), head 60 cm away: the face
// is ~150 px wide, like a webcam user at arm's length.
Camera test_camera(const HeadRotation& r) {
  const double fov = 2 * std::atan(0.5) * 180 / M_PI;
  return Camera::looking_at_head(640, 480, fov, 60, Eigen::Vector3d(0, 0, 5), r);
}

std::array<cv::Point2f, 68> project(const Camera& cam, const LandmarkModelPoints& m,
                                    std::mt19937* rng = nullptr, double sigma_px = 0) {
  std::normal_distribution<double> noise(0, sigma_px > 0 ? sigma_px : 1);
  std::array<cv::Point2f, 68> pts;
  for (int i = 0; i < 68; ++i) {
    Eigen::Vector2d p = cam.project(m.points[i]);
    if (rng != nullptr) p += Eigen::Vector2d(noise(*rng), noise(*rng));
    pts[i] = cv::Point2f(float(p.x()), float(p.y()));
  }
  return pts;
}

std::vector<HeadRotation> test_rotations() {
  std::vector<HeadRotation> rs;
  for (double yaw : {-40, -30, 0, 30, 40})
    for (double pitch : {-10, 0, 10})
      for (double roll : {-10, 0, 10}) rs.push_back({yaw, pitch, roll});
  return rs;
}

TEST(HeadPose, DefaultIntrinsicsAreImageWidthAndCentre) {
  const PoseIntrinsics k = PoseIntrinsics::for_image({640, 480});
  EXPECT_EQ(k.fx, 640);
  EXPECT_EQ(k.fy, 640);
  EXPECT_EQ(k.cx, 320);
  EXPECT_EQ(k.cy, 240);
  EXPECT_EQ(PoseIntrinsics::for_image({640, 480}, 900).fx, 900);
  EXPECT_THROW(PoseIntrinsics::for_image({0, 480}), Error);
}

TEST(HeadPose, ExactOnNoiseFreeProjections) {
  const PoseIntrinsics k = PoseIntrinsics::for_image({640, 480});
  for (const HeadRotation& r : test_rotations()) {
    SCOPED_TRACE(testing::Message()
                 << "yaw " << r.yaw_deg << " pitch " << r.pitch_deg << " roll " << r.roll_deg);
    const Camera cam = test_camera(r);
    ASSERT_NEAR(cam.fx, k.fx, 1e-9);
    const HeadPose p = estimate_head_pose(project(cam, model_points()), model_points(), k);
    EXPECT_NEAR(p.yaw_deg, r.yaw_deg, 1.0);
    EXPECT_NEAR(p.pitch_deg, r.pitch_deg, 1.0);
    EXPECT_NEAR(p.roll_deg, r.roll_deg, 1.0);
    // float pixels are the only error: far below the 1-degree bound.
    EXPECT_NEAR(p.yaw_deg, r.yaw_deg, 0.01);
    EXPECT_LT((p.camera_from_model - cam.R).norm(), 1e-3);
    EXPECT_LT((p.translation_cm - cam.t).norm(), 0.05);
    EXPECT_LT(p.rms_reprojection_px, 0.01);
    // Turned heads are solved without the far half of the jaw (see kDefaultJawHandling);
    // at exactly the threshold either answer is right.
    if (std::abs(r.yaw_deg) != kTurnedYawDeg) {
      EXPECT_EQ(p.num_points, std::abs(r.yaw_deg) > kTurnedYawDeg ? 60 : 68);
    }
  }
}

TEST(HeadPose, WithinThreeDegreesUnderOnePixelNoise) {
  const PoseIntrinsics k = PoseIntrinsics::for_image({640, 480});
  std::mt19937 rng(42);
  double worst = 0, sum = 0;
  int n = 0;
  for (const HeadRotation& r : test_rotations()) {
    for (int trial = 0; trial < 5; ++trial) {
      const HeadPose p =
          estimate_head_pose(project(test_camera(r), model_points(), &rng, 1.0), model_points(), k);
      for (double e : {p.yaw_deg - r.yaw_deg, p.pitch_deg - r.pitch_deg, p.roll_deg - r.roll_deg}) {
        worst = std::max(worst, std::abs(e));
        sum += std::abs(e);
        ++n;
      }
      EXPECT_NEAR(p.rms_reprojection_px, 1.0 * std::sqrt(2.0), 0.5);
    }
  }
  // Measured: worst 0.96 deg, mean 0.22 deg over 675 angles (seed 42).
  EXPECT_LT(worst, 3.0);
  EXPECT_LT(sum / n, 1.0);
  std::printf("1-px noise: worst %.2f deg, mean %.2f deg over %d angles\n", worst, sum / n, n);
}

// The pose's own least squares (Eigen Levenberg-Marquardt) against OpenCV's iterative
// solvePnP, which it replaced, started at the true pose: on 1-px noisy points through a
// 2x focal length (a flatter problem), the reprojection error reached is never above
// OpenCV's, and the two poses agree to a hundredth of a degree.
TEST(HeadPose, ReachesTheLeastSquaresMinimumThatOpenCvsSolverFinds) {
  const PoseIntrinsics k{1280, 1280, 320, 240};
  const cv::Mat kmat = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 1);
  int n = 0;
  for (const HeadRotation& r : test_rotations()) {
    Camera cam = Camera::looking_at_head(640, 480, 2 * std::atan(0.25) * 180 / M_PI, 120,
                                         Eigen::Vector3d(0, 0, 5), r);
    std::vector<cv::Point2f> img;
    std::vector<Eigen::Vector3d> obj;
    std::vector<cv::Point2d> img_d;
    std::vector<cv::Point3d> obj_d;
    for (int i = 17; i < 68; ++i) {
      const Eigen::Vector3d& X = model_points().points[i];
      const Eigen::Vector2d q = cam.project(X) + Eigen::Vector2d(noise(rng), noise(rng));
      img.emplace_back(float(q.x()), float(q.y()));
      obj.push_back(X);
      img_d.emplace_back(img.back().x, img.back().y);
      obj_d.emplace_back(X.x(), X.y(), X.z());
    }
    const HeadPose p = solve_head_pose(img, obj, k);
    cv::Mat R(3, 3, CV_64F), rvec,
        tvec = (cv::Mat_<double>(3, 1) << cam.t.x(), cam.t.y(), cam.t.z());
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R.at<double>(i, j) = cam.R(i, j);
    cv::Rodrigues(R, rvec);
    ASSERT_TRUE(
        cv::solvePnP(obj_d, img_d, kmat, cv::noArray(), rvec, tvec, true, cv::SOLVEPNP_ITERATIVE));
    std::vector<cv::Point2d> proj;
    cv::projectPoints(obj_d, rvec, tvec, kmat, cv::noArray(), proj);
    double sq = 0;
    for (size_t i = 0; i < proj.size(); ++i) sq += (proj[i] - img_d[i]).dot(proj[i] - img_d[i]);
    const double opencv_rms = std::sqrt(sq / double(proj.size()));
    EXPECT_LE(p.rms_reprojection_px, opencv_rms + 1e-6)
        << "yaw " << r.yaw_deg << " pitch " << r.pitch_deg << " roll " << r.roll_deg;
    cv::Rodrigues(rvec, R);
    Eigen::Matrix3d Rcv;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Rcv(i, j) = R.at<double>(i, j);
    const double angle_deg =
        Eigen::AngleAxisd(Rcv.transpose() * p.camera_from_model).angle() * 180 / M_PI;
    EXPECT_LT(angle_deg, 0.01) << "yaw " << r.yaw_deg << " pitch " << r.pitch_deg;
    ++n;
  }
  EXPECT_EQ(n, 45);
}

// What a 2D detector does with a turned head: the jaw points on the side turned away
// follow the cheek's silhouette instead of fixed points of the face. Those 8 points
// (landmarks 10-17 when yaw > 0, 1-8 when yaw < 0, camera.h conventions) are moved
// `shift_px` towards the face's middle, and every point gets 0.5 px of noise.
std::array<cv::Point2f, 68> turned_detection(const HeadRotation& r, std::mt19937& rng,
                                             float shift_px) {
  std::array<cv::Point2f, 68> pts = project(test_camera(r), model_points(), &rng, 0.5);
  const cv::Point2f nose = pts[30];
  const int first_far = r.yaw_deg > 0 ? 9 : 0;
  for (int i = first_far; i < first_far + 8; ++i) {
    const cv::Point2f towards = nose - pts[i];
    pts[i] += towards * (shift_px / float(cv::norm(towards)));
  }
  return pts;
}

// The default jaw handling drops the far side of a turned head, so a wrong far-side jaw
// costs nothing; using the wrong side (or every point) lets it pull the pose.
TEST(HeadPose, TurnedHeadsWithADetectorLikeJawStayAccurate) {
  const PoseIntrinsics k = PoseIntrinsics::for_image({640, 480});
  std::mt19937 rng(7);
  double worst_default = 0, worst_all = 0;
  for (double yaw : {-45, -38, 38, 45})
    for (double pitch : {-8, 0, 8}) {
      const HeadRotation r{yaw, pitch, pitch / 2};
      SCOPED_TRACE(testing::Message() << "yaw " << yaw << " pitch " << pitch);
      const auto pts = turned_detection(r, rng, 12);
      const HeadPose p = estimate_head_pose(pts, model_points(), k);
      EXPECT_EQ(p.num_points, 60);
      const HeadPose all = estimate_head_pose(pts, model_points(), k, JawHandling::kAllPoints);
      for (double e : {p.yaw_deg - r.yaw_deg, p.pitch_deg - r.pitch_deg, p.roll_deg - r.roll_deg})
        worst_default = std::max(worst_default, std::abs(e));
      worst_all = std::max(worst_all, std::abs(all.yaw_deg - r.yaw_deg));
    }
  std::printf(
      "turned, far jaw shifted 12 px, 0.5 px noise: worst error %.2f deg (default), yaw %.2f deg "
      "(all points)\n",
      worst_default, worst_all);
  EXPECT_LT(worst_default, 1.5);
  EXPECT_GT(worst_all, 2 * worst_default) << "the test's jaw shift should matter";
}

TEST(HeadPose, ExplicitPointsNeedNoFaceModel) {
  // A non-planar set of points (a box with a raised centre), seen from an oblique camera.
  std::vector<Eigen::Vector3d> obj;
  for (double x : {-5, 5})
    for (double y : {-4, 4})
      for (double z : {0, 3}) obj.emplace_back(x, y, z);
  obj.emplace_back(0, 0, 6);
  const HeadRotation r{25, -15, 5};
  const Camera cam = Camera::looking_at_head(800, 600, 60, 50, Eigen::Vector3d::Zero(), r);
  std::vector<cv::Point2f> img;
  for (const auto& p : obj) {
    const Eigen::Vector2d q = cam.project(p);
    img.emplace_back(float(q.x()), float(q.y()));
  }
  PoseIntrinsics k{cam.fx, cam.fy, cam.cx, cam.cy};
  const HeadPose p = solve_head_pose(img, obj, k);
  EXPECT_NEAR(p.yaw_deg, r.yaw_deg, 0.01);
  EXPECT_NEAR(p.pitch_deg, r.pitch_deg, 0.01);
  EXPECT_NEAR(p.roll_deg, r.roll_deg, 0.01);
  EXPECT_EQ(p.num_points, 9);
  EXPECT_LT((p.translation_cm - cam.t).norm(), 0.01);
}

TEST(HeadPose, EveryJawHandlingIsExactOnNoiseFreePoints) {
  // The synthetic jaw points are the standard vertices, so only the substitutes miss.
  const PoseIntrinsics k = PoseIntrinsics::for_image({640, 480});
  const HeadRotation r{40, 5, -5};
  const auto pts = project(test_camera(r), model_points());
  const int expected_points[] = {68, 51, 60, 68, 68};
  for (JawHandling jaw :
       {JawHandling::kAllPoints, JawHandling::kDropWhenTurned, JawHandling::kDropFarSide,
        JawHandling::kFarSubstitutes, JawHandling::kNearSubstitutes}) {
    const HeadPose p = estimate_head_pose(pts, model_points(), k, jaw);
    EXPECT_EQ(p.num_points, expected_points[int(jaw)]);
    const bool exact = jaw != JawHandling::kFarSubstitutes && jaw != JawHandling::kNearSubstitutes;
    EXPECT_NEAR(p.yaw_deg, r.yaw_deg, exact ? 0.01 : 5.0) << int(jaw);
    EXPECT_EQ(p.rms_reprojection_px < 0.01, exact) << int(jaw);
  }
  // Below the threshold every handling uses all 68 standard vertices.
  const HeadPose frontal = estimate_head_pose(project(test_camera({10, 0, 0}), model_points()),
                                              model_points(), k, JawHandling::kFarSubstitutes);
  EXPECT_EQ(frontal.num_points, 68);
  EXPECT_LT(frontal.rms_reprojection_px, 0.01);
}

TEST(HeadPose, AGuessFromThePreviousFrameGivesTheSamePose) {
  const PoseIntrinsics k = PoseIntrinsics::for_image({640, 480});
  const auto frame1 = project(test_camera({20, 5, 0}), model_points());
  const auto frame2 = project(test_camera({24, 4, 2}), model_points());
  std::vector<cv::Point2f> img(frame2.begin(), frame2.end());
  std::vector<Eigen::Vector3d> obj(model_points().points.begin(), model_points().points.end());
  const HeadPose previous = estimate_head_pose(frame1, model_points(), k);
  const HeadPose tracked = solve_head_pose(img, obj, k, &previous);
  EXPECT_NEAR(tracked.yaw_deg, 24, 0.01);
  EXPECT_NEAR(tracked.pitch_deg, 4, 0.01);
  EXPECT_NEAR(tracked.roll_deg, 2, 0.01);
  // A guess that puts the head behind the camera falls back to the default seeds.
  HeadPose behind = previous;
  behind.translation_cm.z() = -60;
  EXPECT_NEAR(solve_head_pose(img, obj, k, &behind).yaw_deg, 24, 0.01);
}

TEST(HeadPose, RejectsBadInput) {
  const PoseIntrinsics k = PoseIntrinsics::for_image({640, 480});
  const std::vector<Eigen::Vector3d> six(6, Eigen::Vector3d(1, 2, 3));
  EXPECT_THROW(solve_head_pose(std::vector<cv::Point2f>(5), std::vector<Eigen::Vector3d>(5), k),
               Error);
  EXPECT_THROW(solve_head_pose(std::vector<cv::Point2f>(7), six, k), Error);
  // All landmarks on one pixel: no scale to start from.
  EXPECT_THROW(solve_head_pose(std::vector<cv::Point2f>(6, {100, 100}), six, k), Error);
  std::array<cv::Point2f, 68> pts = project(test_camera({}), model_points());
  pts[40].x = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(estimate_head_pose(pts, model_points(), k), Error);
  EXPECT_THROW(solve_head_pose(std::vector<cv::Point2f>(6), six, PoseIntrinsics{}), Error);
}

TEST(HeadPose, RejectsAShapeOfTheWrongSize) {
  EXPECT_THROW(LandmarkModelPoints::from_model(face_model(), std::vector<float>(10)), Error);
}

}  // namespace
}  // namespace headcast
