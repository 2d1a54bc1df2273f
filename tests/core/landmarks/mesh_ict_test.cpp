// The 468-point -> ICT tables (data/mediapipe/ict_correspondence_geometric.txt, and the
// calibrated ict_correspondence.txt that headcast uses) against the geometries they join, and the
// head pose from the 468 points against the subject's shape on the bundled head-turn renders (exact
// pose in data/samples/head_turn.json).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "core/common/error.h"
#include "core/database/head_database.h"
#include "core/landmarks/dense_head_pose.h"
#include "core/landmarks/landmarker.h"
#include "core/landmarks/mesh_ibug68.h"
#include "core/landmarks/mesh_ict_correspondence.h"
#include "core/model/face_model.h"

namespace headcast {
namespace {

const std::string kData = HEADCAST_TEST_DATA_DIR;

const FaceModel& model() {
  static const FaceModel m = FaceModel::load_default();
  return m;
}

std::vector<Eigen::Vector3d> canonical() {
  std::ifstream in(kData + "/mediapipe/canonical_face.obj");
  std::vector<Eigen::Vector3d> v;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream s(line.substr(2));
    Eigen::Vector3d p;
    s >> p.x() >> p.y() >> p.z();
    v.push_back(p);
  }
  return v;
}

Eigen::Matrix3Xd columns(const std::vector<Eigen::Vector3d>& v) {
  Eigen::Matrix3Xd m(3, v.size());
  for (size_t i = 0; i < v.size(); ++i) m.col(i) = v[i];
  return m;
}

MeshIctCorrespondence geometric_table() {
  return MeshIctCorrespondence::load(kData + "/mediapipe/ict_correspondence_geometric.txt");
}

TEST(MeshIctCorrespondence, TheNeutralsPointsReproduceTheCanonicalLayout) {
  const auto table = geometric_table();
  const auto on_ict = table.points(model().neutral());
  const auto canon = canonical();
  ASSERT_EQ(canon.size(), 468u);
  // Similarity from the ICT points onto MediaPipe's canonical face (both cm).
  const Eigen::Matrix3Xd from = columns(on_ict), to = columns(canon);
  const Eigen::Matrix4d t = Eigen::umeyama(from, to, true);
  double sq = 0;
  for (int i = 0; i < 468; ++i)
    sq += ((t.topLeftCorner<3, 3>() * from.col(i) + t.topRightCorner<3, 1>()) - to.col(i))
              .squaredNorm();
  const double rms_mm = 10 * std::sqrt(sq / 468);
  std::printf("468 points on the ICT neutral vs the canonical face: RMS %.2f mm\n", rms_mm);
  EXPECT_LT(rms_mm, 1.7);  // measured 1.42 mm
}

TEST(MeshIctCorrespondence, TheSixtyEightSubsetSitsOnTheIctLandmarkVertices) {
  const auto on_ict = MeshIctCorrespondence::load().points(model().neutral());
  const auto& n = model().neutral();
  double sum = 0;
  for (int i = 17; i < 68; ++i) {
    const int v = model().landmark_vertices()[i];
    sum +=
        (on_ict[kMeshToIbug68[i]] - Eigen::Vector3d(n[3 * v], n[3 * v + 1], n[3 * v + 2])).norm();
  }
  const double mean_mm = 10 * sum / 51;
  std::printf("iBUG 18-68 through the table vs the ICT landmark vertices: mean %.2f mm\n", mean_mm);
  EXPECT_LT(mean_mm, 4.0);  // measured 3.58 mm: the table follows the whole surface, not these 51
}

// The calibration moves points by what the network's habits are (a few mm; the face oval,
// which the network puts on the visible outline, up to 2 cm), not anywhere.
TEST(MeshIctCorrespondence, TheCalibratedTableIsTheGeometricOneMovedALittle) {
  const auto before = geometric_table().points(model().neutral());
  const auto after = MeshIctCorrespondence::load().points(model().neutral());
  std::vector<double> moved_mm;
  for (int i = 0; i < 468; ++i) moved_mm.push_back(10 * (after[i] - before[i]).norm());
  std::sort(moved_mm.begin(), moved_mm.end());
  std::printf("calibration moved the points: median %.2f mm, largest %.2f mm\n", moved_mm[234],
              moved_mm.back());
  EXPECT_GT(moved_mm[234], 1.0);  // measured 2.56 mm: it is calibrated at all
  EXPECT_LT(moved_mm[234], 4.0);
  EXPECT_LT(moved_mm.back(), 25.0);  // measured 20.2 mm (oval point 361)
}

TEST(MeshIctCorrespondence, PointsFollowTheShape) {
  const auto table = MeshIctCorrespondence::load();
  std::vector<float> moved = model().neutral();
  for (size_t i = 0; i < moved.size(); i += 3) moved[i + 1] += 2.0f;  // 2 cm up
  const auto a = table.points(model().neutral()), b = table.points(moved);
  for (int i = 0; i < 468; ++i) EXPECT_NEAR((b[i] - a[i]).y(), 2.0, 1e-5);
  EXPECT_THROW(table.points(std::vector<float>(30, 0.f)), Error);
}

TEST(MeshIctCorrespondence, AMissingTableNamesTheFile) {
  try {
    MeshIctCorrespondence::load("/nonexistent/table.txt");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/table.txt"), std::string::npos);
  }
}

// Yaw and pitch MAE over the bundled video (yaw -40..40, pitch +-5), the mesh landmarker
// following the face from frame to frame, the pose solved against `shape`.
struct PoseErrors {
  double yaw = 0, pitch = 0;
  double yaw_bias = 0, pitch_bias = 0;  // mean signed error
  double yaw_beyond_30 = 0;             // MAE where |true yaw| > 30
  int frames = 0, beyond_30 = 0;
};
PoseErrors dense_pose_errors(const std::vector<float>& shape) {
  PoseErrors e;
  std::ifstream f(kData + "/samples/head_turn.json");
  const nlohmann::json meta = nlohmann::json::parse(f);
  cv::VideoCapture video(kData + "/samples/head_turn.avi");
  const auto detector = make_landmark_detector(Landmarker::kMesh);
  const auto points = MeshIctCorrespondence::load().points(shape);
  const PoseIntrinsics k = PoseIntrinsics::for_image({int(meta["width"]), int(meta["height"])},
                                                     double(meta["focal_px"]));
  FaceLandmarks face;
  cv::Mat img;
  for (int i = 0; video.read(img); ++i) {
    if (i == 0) {
      const auto faces = detector->detect(img);
      if (faces.empty()) break;
      face = faces[0];
    } else {
      face = detector->follow(img, face);
    }
    const HeadPose p = estimate_head_pose_dense(face.mesh468, points, k);
    const double true_yaw = meta["frames"][i]["yaw"], dy = p.yaw_deg - true_yaw;
    const double dp = p.pitch_deg - double(meta["frames"][i]["pitch"]);
    e.yaw += std::abs(dy);
    e.pitch += std::abs(dp);
    e.yaw_bias += dy;
    e.pitch_bias += dp;
    if (std::abs(true_yaw) > 30) {
      e.yaw_beyond_30 += std::abs(dy);
      ++e.beyond_30;
    }
    ++e.frames;
  }
  e.yaw /= std::max(1, e.frames);
  e.pitch /= std::max(1, e.frames);
  e.yaw_bias /= std::max(1, e.frames);
  e.pitch_bias /= std::max(1, e.frames);
  e.yaw_beyond_30 /= std::max(1, e.beyond_30);
  return e;
}

TEST(DenseHeadPose, OnTheHeadTurnRendersAgainstTheSubjectsShape) {
  std::ifstream f(kData + "/samples/head_turn.json");
  if (!f) GTEST_SKIP() << "no data/samples/head_turn.json";
  const uint64_t seed = nlohmann::json::parse(f)["subject"]["identity_seed"];
  const PoseErrors own = dense_pose_errors(sample_database_heads(model(), 1, seed)[0].vertices);
  const PoseErrors neutral = dense_pose_errors(model().neutral());
  std::printf(
      "dense pose, %d frames: subject's shape yaw MAE %.2f (bias %+.2f, beyond 30 degrees %.2f) "
      "pitch MAE "
      "%.2f (bias %+.2f); neutral yaw %.2f pitch %.2f\n",
      own.frames, own.yaw, own.yaw_bias, own.yaw_beyond_30, own.pitch, own.pitch_bias, neutral.yaw,
      neutral.pitch);
  EXPECT_EQ(own.frames, 150);
  // Measured 2026-12-24 with the calibrated table: yaw 1.22 (bias +0.94), pitch 0.81 (bias
  // -0.37); the geometric table gave yaw 0.92, pitch 2.89 (bias -2.89), so a table that
  // lost its calibration fails the pitch bound.
  EXPECT_LE(own.yaw, 2.0);
  EXPECT_LE(own.pitch, 1.5);
  EXPECT_LE(std::abs(own.pitch_bias), 1.0);
}

}  // namespace
}  // namespace headcast
