// core/expression: the 53 weights from landmarks. The references are fixed: landmarks are
// projected from the ICT model itself with known weights (jawOpen 0.7, eyeBlink 1.0, a
// smile), through a known camera, and the pose given to the solver is the one the tracker
// would estimate (solvePnP against the expressionless identity), not the true one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/common/error.h"
#include "core/database/head_sampler.h"
#include "core/expression/expression_solver.h"
#include "core/expression/live_expression.h"
#include "core/model/face_model.h"
#include "core/render/camera.h"

namespace headcast {
namespace {

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

int index_of(const std::string& name) {
  const auto& n = model().expression_names();
  const auto it = std::find(n.begin(), n.end(), name);
  if (it == n.end()) throw Error("no expression " + name);
  return static_cast<int>(it - n.begin());
}

// An identity 1.5 sd away from the mean on its first modes (not the neutral).
std::vector<float> identity_shape() { return model().shape({1.2f, -0.8f, 0.6f, 0.5f, -0.4f}); }

struct Scene {
  std::array<cv::Point2f, 68> landmarks;
  HeadPose tracker_pose;
  PoseIntrinsics intrinsics;
};

// The face with `weights` seen at `rotation` from 50 cm by a 640x480 camera (focal = width,
// as PoseIntrinsics::for_image), plus the pose a tracker would estimate from its landmarks.
Scene scene(const std::vector<float>& identity, const std::vector<float>& weights, HeadRotation rotation = {}) {
  std::vector<float> shape = identity;
  model().add_expression(weights, shape);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int v : model().landmark_vertices()) centre += Eigen::Vector3d(identity[3 * v], identity[3 * v + 1], identity[3 * v + 2]);
  centre /= 68;
  const double fov = 2 * std::atan(0.5) * 180 / M_PI;
  const Camera cam = Camera::looking_at_head(640, 480, fov, 50, centre, rotation);
  Scene s;
  for (int i = 0; i < 68; ++i) {
    const int v = model().landmark_vertices()[i];
    const Eigen::Vector2d p = cam.project(Eigen::Vector3d(shape[3 * v], shape[3 * v + 1], shape[3 * v + 2]));
    s.landmarks[i] = cv::Point2f(float(p.x()), float(p.y()));
  }
  s.intrinsics = PoseIntrinsics::for_image({640, 480});
  s.tracker_pose = estimate_head_pose(s.landmarks, LandmarkModelPoints::from_model(model(), identity), s.intrinsics,
                                      JawHandling::kAllPoints);
  return s;
}

std::vector<float> weights_with(std::initializer_list<std::pair<const char*, float>> set) {
  std::vector<float> w(model().num_expressions(), 0.f);
  for (const auto& [name, v] : set) w[index_of(name)] = v;
  return w;
}

std::vector<float> solve(const ExpressionSolver& solver, const Scene& s) {
  return solver.solve(s.landmarks, s.tracker_pose, s.intrinsics).weights;
}

ExpressionSolver identity_solver(const ExpressionSolverParams& p = {}) {
  ExpressionSolver solver(model(), p);
  solver.set_identity(identity_shape());
  return solver;
}

// The largest weight outside `planted`.
float largest_other(const std::vector<float>& w, std::initializer_list<const char*> planted) {
  float m = 0;
  for (int j = 0; j < static_cast<int>(w.size()); ++j) {
    bool is_planted = false;
    for (const char* n : planted) is_planted |= j == index_of(n);
    if (!is_planted) m = std::max(m, w[j]);
  }
  return m;
}

TEST(ExpressionSolver, ANeutralFaceGivesNoExpression) {
  const auto w = solve(identity_solver(), scene(identity_shape(), {}));
  ASSERT_EQ(w.size(), 53u);
  for (int j = 0; j < 53; ++j) EXPECT_LT(w[j], 0.02f) << model().expression_names()[j];
}

TEST(ExpressionSolver, RecoversJawOpen) {
  const auto w = solve(identity_solver(), scene(identity_shape(), weights_with({{"jawOpen", 0.7f}})));
  EXPECT_NEAR(w[index_of("jawOpen")], 0.7f, 0.05f);
  EXPECT_LT(largest_other(w, {"jawOpen"}), 0.1f);
}

TEST(ExpressionSolver, RecoversABlinkOfBothEyes) {
  const auto w = solve(identity_solver(), scene(identity_shape(), weights_with({{"eyeBlink_L", 1.0f}, {"eyeBlink_R", 1.0f}})));
  EXPECT_NEAR(w[index_of("eyeBlink_L")], 1.0f, 0.1f);
  EXPECT_NEAR(w[index_of("eyeBlink_R")], 1.0f, 0.1f);
  EXPECT_LT(largest_other(w, {"eyeBlink_L", "eyeBlink_R"}), 0.1f);
}

TEST(ExpressionSolver, TellsTheLeftEyeFromTheRight) {
  const auto w = solve(identity_solver(), scene(identity_shape(), weights_with({{"eyeBlink_L", 1.0f}})));
  EXPECT_NEAR(w[index_of("eyeBlink_L")], 1.0f, 0.1f);
  EXPECT_LT(w[index_of("eyeBlink_R")], 0.1f);
}

TEST(ExpressionSolver, RecoversASmileOnATurnedHead) {
  HeadRotation r;
  r.yaw_deg = 20, r.pitch_deg = -5;
  const auto w = solve(identity_solver(), scene(identity_shape(), weights_with({{"mouthSmile_L", 0.8f}, {"mouthSmile_R", 0.8f}, {"jawOpen", 0.3f}}), r));
  // The jaw outline counts little (ExpressionSolverParams::jaw_weight), so a smile is a
  // little less pinned down than a jaw or a blink.
  EXPECT_NEAR(w[index_of("mouthSmile_L")], 0.8f, 0.16f);
  EXPECT_NEAR(w[index_of("mouthSmile_R")], 0.8f, 0.16f);
  EXPECT_NEAR(w[index_of("jawOpen")], 0.3f, 0.08f);
  EXPECT_LT(largest_other(w, {"mouthSmile_L", "mouthSmile_R", "jawOpen"}), 0.15f);
}

// The pose refinement is what makes an open jaw come out right: the tracker's pose, fitted
// to a closed mouth, is pitched by the chin. Without it the same solve is worse.
TEST(ExpressionSolver, RefiningThePoseMattersForAnOpenJaw) {
  const Scene s = scene(identity_shape(), weights_with({{"jawOpen", 1.0f}}));
  ExpressionSolverParams fixed;
  fixed.refine_pose = false;
  const auto refined = identity_solver().solve(s.landmarks, s.tracker_pose, s.intrinsics);
  const auto unrefined = identity_solver(fixed).solve(s.landmarks, s.tracker_pose, s.intrinsics);
  EXPECT_NEAR(refined.weights[index_of("jawOpen")], 1.0f, 0.05f);
  EXPECT_LT(refined.rms_eye_distances, 0.25 * unrefined.rms_eye_distances);
  EXPECT_LT(refined.rms_eye_distances, 2e-3);
}

// The prior: a large one shrinks every weight (and the solver must apply it).
TEST(ExpressionSolver, ALargePriorShrinksTheWeights) {
  ExpressionSolverParams strong;
  strong.prior = 1.0;
  const Scene s = scene(identity_shape(), weights_with({{"jawOpen", 0.7f}}));
  const float normal = solve(identity_solver(), s)[index_of("jawOpen")];
  const float shrunk = solve(identity_solver(strong), s)[index_of("jawOpen")];
  EXPECT_LT(shrunk, 0.5f * normal);
}

// Weights stay in [0, 1]: a jaw opened further than the rig's 1 gives 1, not more.
TEST(ExpressionSolver, WeightsStayInTheUnitRange) {
  const auto w = solve(identity_solver(), scene(identity_shape(), weights_with({{"jawOpen", 1.4f}})));
  for (float v : w) {
    EXPECT_GE(v, 0.f);
    EXPECT_LE(v, 1.f);
  }
  EXPECT_GT(w[index_of("jawOpen")], 0.95f);
}

// The identity matters: solving against the neutral face for a different person's
// landmarks is worse than against that person's shape.
TEST(ExpressionSolver, UsesTheIdentityItIsGiven) {
  const Scene s = scene(identity_shape(), weights_with({{"jawOpen", 0.7f}}));
  ExpressionSolver neutral(model());
  const auto own = identity_solver().solve(s.landmarks, s.tracker_pose, s.intrinsics);
  const auto other = neutral.solve(s.landmarks, s.tracker_pose, s.intrinsics);
  EXPECT_LT(own.rms_eye_distances, 0.5 * other.rms_eye_distances);
}

// A landmarker's own bias: where it puts the points on every face, expression or not
// (dlib's mouth corners, brows and chin sit 1-3 px off the ICT landmark vertices). Fixed
// offsets in pixels, none of them an identity or an expression of the model.
Scene with_bias(Scene s) {
  for (int i : {48, 54}) s.landmarks[i].y += 2.0f;                    // mouth corners low
  s.landmarks[48].x -= 1.5f, s.landmarks[54].x += 1.5f;               // and wide
  for (int i = 17; i <= 26; ++i) s.landmarks[i].y -= 2.0f;            // brows high
  s.landmarks[8].y += 1.5f;                                           // chin low
  for (int i : {31, 35}) s.landmarks[i].x += i == 31 ? -1.0f : 1.0f;  // nostrils wide
  return s;
}

float sum_of_weights(const std::vector<float>& w, int except = -1) {
  float sum = 0;
  for (int j = 0; j < static_cast<int>(w.size()); ++j)
    if (j != except) sum += w[j];
  return sum;
}

// Neutral calibration: with the bias, the neutral face reads as an expression; calibrated
// on that neutral frame, it reads as none, and a jaw opened to 0.7 with the same bias comes
// out at 0.7 with nothing else beside it.
TEST(ExpressionSolver, NeutralCalibrationTakesOutTheLandmarkersOwnBias) {
  const Scene neutral = with_bias(scene(identity_shape(), {}));
  const Scene open = with_bias(scene(identity_shape(), weights_with({{"jawOpen", 0.7f}})));
  ExpressionSolver solver = identity_solver();
  const auto before = solve(solver, neutral);
  EXPECT_GT(sum_of_weights(before), 0.5f)
      << "the bias alone reads as an expression (else this test shows nothing)";
  solver.calibrate_neutral(neutral.landmarks, neutral.tracker_pose, neutral.intrinsics);
  const auto after = solve(solver, neutral);
  for (int j = 0; j < 53; ++j) EXPECT_LT(after[j], 0.02f) << model().expression_names()[j];
  const auto w = solve(solver, open);
  EXPECT_NEAR(w[index_of("jawOpen")], 0.7f, 0.05f);
  EXPECT_LT(largest_other(w, {"jawOpen"}), 0.1f);
  EXPECT_LT(sum_of_weights(w, index_of("jawOpen")),
            0.5f * sum_of_weights(solve(identity_solver(), open), index_of("jawOpen")));
}

// The calibration moves the points in the neutral frame's image plane only, at their depth:
// the same face seen turned by 20 degrees still solves as no expression, and the calibration
// is the shape's: set_identity() drops it.
TEST(ExpressionSolver, NeutralCalibrationHoldsOnATurnedHeadAndGoesWithANewIdentity) {
  const Scene neutral = scene(identity_shape(), {});
  Scene biased = with_bias(neutral);
  ExpressionSolver solver = identity_solver();
  solver.calibrate_neutral(biased.landmarks, biased.tracker_pose, biased.intrinsics);
  HeadRotation turned;
  turned.yaw_deg = 20;
  // The exact projections of the turned face, shifted by the calibrated offsets as the
  // landmarker would shift them (roughly: the same pixel offsets).
  Scene t = with_bias(scene(identity_shape(), {}, turned));
  EXPECT_LT(sum_of_weights(solve(solver, t)), 0.5f * sum_of_weights(solve(identity_solver(), t)));
  solver.set_identity(identity_shape());
  EXPECT_GT(sum_of_weights(solve(solver, biased)), 0.5f) << "a new identity starts uncalibrated";
  // Unbiased exact points of the neutral face: a solver calibrated on them changes nothing.
  ExpressionSolver exact = identity_solver();
  exact.calibrate_neutral(neutral.landmarks, neutral.tracker_pose, neutral.intrinsics);
  const auto w = solve(exact, scene(identity_shape(), weights_with({{"jawOpen", 0.7f}})));
  EXPECT_NEAR(w[index_of("jawOpen")], 0.7f, 0.05f);
  EXPECT_LT(largest_other(w, {"jawOpen"}), 0.1f);
}

// The tracking loop's side: LiveExpression calibrates on the frame it is handed with a
// new shape (the pipeline hands the frontal view the shape was made from), on its next solve.
TEST(LiveExpression, CalibratesOnTheNeutralFrameOfTheShapeItIsGiven) {
  const Scene neutral = with_bias(scene(identity_shape(), {}));
  TrackedFace face;
  face.found = true;
  face.landmarks.points = neutral.landmarks;
  face.pose = neutral.tracker_pose;
  const cv::Size size(640, 480);
  const auto shape = std::make_shared<const std::vector<float>>(identity_shape());
  LiveExpression plain(model(), 0);
  plain.set_identity(shape);
  EXPECT_GT(sum_of_weights(plain.solve(face, size)), 0.5f);
  LiveExpression calibrated(model(), 0);
  calibrated.set_identity(shape, LiveExpression::NeutralFrame{face.landmarks, face.pose, size});
  const auto w = calibrated.solve(face, size);
  ASSERT_EQ(w.size(), 53u);
  for (int j = 0; j < 53; ++j) EXPECT_LT(w[j], 0.02f) << model().expression_names()[j];
  // The next shape without a neutral frame starts uncalibrated again.
  calibrated.set_identity(shape);
  EXPECT_GT(sum_of_weights(calibrated.solve(face, size)), 0.5f);
}

TEST(ExpressionSolver, BadInputIsAClearError) {
  ExpressionSolver solver(model());
  Scene s = scene(model().neutral(), {});
  EXPECT_THROW(solver.set_identity(std::vector<float>(10, 0.f)), Error);
  Scene nan = s;
  nan.landmarks[30].x = NAN;
  EXPECT_THROW(solver.solve(nan.landmarks, nan.tracker_pose, nan.intrinsics), Error);
  Scene behind = s;
  behind.tracker_pose.translation_cm = -behind.tracker_pose.translation_cm;
  EXPECT_THROW(solver.solve(behind.landmarks, behind.tracker_pose, behind.intrinsics), Error);
  EXPECT_THROW(solver.calibrate_neutral(nan.landmarks, nan.tracker_pose, nan.intrinsics), Error);
  EXPECT_THROW(solver.calibrate_neutral(behind.landmarks, behind.tracker_pose, behind.intrinsics),
               Error);
}

}  // namespace
}  // namespace headcast
