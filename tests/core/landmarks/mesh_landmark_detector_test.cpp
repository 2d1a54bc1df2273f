// The `mesh` landmarker (BlazeFace + MediaPipe's 468-point network, 68 iBUG points by
// mesh_ibug68.h) against the exact landmarks of the bundled head-turn video
// (data/samples/head_turn.json: an ICT head rendered at yaw -40..40, the true iBUG points
// projected), and both landmarkers behind the one interface.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/common/error.h"
#include "core/landmarks/landmarker.h"
#include "tests/core/landmarks/head_turn_truth.h"
#include "core/landmarks/mesh_ibug68.h"

namespace headcast {
namespace {

const std::string kData = HEADCAST_TEST_DATA_DIR;

using testing::head_turn_frames;
using testing::median;
using testing::nme;
using Frame = testing::HeadTurnFrame;

LandmarkDetector& mesh() {
  static const std::unique_ptr<LandmarkDetector> d = make_landmark_detector(Landmarker::kMesh);
  return *d;
}

TEST(MeshToIbug68, IsSixtyEightDistinctMeshPoints) {
  std::set<int> seen(kMeshToIbug68.begin(), kMeshToIbug68.end());
  EXPECT_EQ(seen.size(), 68u);
  EXPECT_GE(*seen.begin(), 0);
  EXPECT_LT(*seen.rbegin(), 468);
}

TEST(Landmarker, NamesParseAndUnknownOnesAreRejected) {
  EXPECT_EQ(parse_landmarker("mesh"), Landmarker::kMesh);
  EXPECT_EQ(parse_landmarker("dlib"), Landmarker::kDlib);
  EXPECT_STREQ(landmarker_name(Landmarker::kMesh), "mesh");
  try {
    parse_landmarker("hog");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("hog"), std::string::npos);
  }
}

TEST(Landmarker, MissingMeshModelsNameTheFile) {
  try {
    make_mesh_landmark_detector("/nonexistent/dir");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/face_detection_short_range.onnx"),
              std::string::npos)
        << e.what();
  }
}

TEST(MeshLandmarker, FindsTheFaceOfTheBundledSamplePhotoWhereDlibDoes) {
  const cv::Mat photo = cv::imread(kData + "/samples/frontal.jpg");
  ASSERT_FALSE(photo.empty());
  const auto faces = mesh().detect(photo);
  ASSERT_EQ(faces.size(), 1u);
  EXPECT_GT(faces[0].confidence, 0.9);
  EXPECT_EQ(faces[0].mesh468.size(), 468u);
  // dlib keeps working behind the same interface, and the two agree on this face.
  const auto dlib_faces = make_landmark_detector(Landmarker::kDlib)->detect(photo);
  ASSERT_EQ(dlib_faces.size(), 1u);
  EXPECT_GT(dlib_faces[0].confidence, 0.5);
  EXPECT_TRUE(dlib_faces[0].mesh468.empty());
  const double inner = nme(faces[0].points, dlib_faces[0].points, 17);
  RecordProperty("nme_mesh_vs_dlib_18_68", std::to_string(inner));
  EXPECT_LT(inner, 0.06) << "points 18-68, mesh against dlib";
}

TEST(MeshLandmarker, Ibug68NmeOnTheHeadTurnRenders) {
  const auto frames = head_turn_frames(5);
  if (frames.empty()) GTEST_SKIP() << "no data/samples/head_turn.{avi,json}";
  std::vector<double> all, inner, all_dlib;
  auto dlib = make_landmark_detector(Landmarker::kDlib);
  int found = 0;
  for (const Frame& fr : frames) {
    const auto faces = mesh().detect(fr.image);
    if (faces.empty()) continue;
    ++found;
    all.push_back(nme(faces[0].points, fr.truth));
    inner.push_back(nme(faces[0].points, fr.truth, 17));
    const auto d = dlib->detect(fr.image);
    if (!d.empty()) all_dlib.push_back(nme(d[0].points, fr.truth));
  }
  std::printf("mesh: %d of %zu frames, NME median %.4f (18-68: %.4f), dlib median %.4f on %zu\n",
              found, frames.size(), median(all), median(inner),
              all_dlib.empty() ? -1.0 : median(all_dlib), all_dlib.size());
  EXPECT_EQ(found, int(frames.size())) << "BlazeFace finds the face at every yaw up to 40";
  // Measured 5.5 % and 3.3 %; the commonly circulated 468->68 table gives 6.8 % and 3.9 %.
  EXPECT_LT(median(all), 0.062);
  EXPECT_LT(median(inner), 0.037);
}

TEST(MeshLandmarker, FollowsTheVideoFromItsOwnRoi) {
  const auto frames = head_turn_frames(1);
  if (frames.empty()) GTEST_SKIP() << "no data/samples/head_turn.{avi,json}";
  ASSERT_TRUE(mesh().follows_own_roi());
  auto faces = mesh().detect(frames[0].image);
  ASSERT_FALSE(faces.empty());
  FaceLandmarks f = faces[0];
  std::vector<double> err;
  double worst_confidence = 1;
  for (size_t i = 1; i < frames.size(); ++i) {
    f = mesh().follow(frames[i].image, f);
    err.push_back(nme(f.points, frames[i].truth, 17));
    worst_confidence = std::min(worst_confidence, f.confidence);
  }
  std::printf("follow: NME 18-68 median %.4f, max %.4f, lowest confidence %.3f\n", median(err),
              *std::max_element(err.begin(), err.end()), worst_confidence);
  EXPECT_LT(median(err), 0.04);  // measured 3.3 %
  EXPECT_LT(*std::max_element(err.begin(), err.end()), 0.06) << "never loses the face";
  EXPECT_GT(worst_confidence, 0.9);
}

// A rolled face: the ROI turns with it (BlazeFace's eye keypoints, then the points' own
// eye corners), so the points stay as good as upright.
TEST(MeshLandmarker, FollowsTheRollOfATiltedHead) {
  const auto frames = head_turn_frames(50);
  if (frames.empty()) GTEST_SKIP() << "no data/samples/head_turn.{avi,json}";
  for (double roll : {-25.0, 25.0}) {
    SCOPED_TRACE(roll);
    const Frame& fr = frames[0];
    const cv::Point2f centre(fr.image.cols / 2.f, fr.image.rows / 2.f);
    const cv::Mat m = cv::getRotationMatrix2D(centre, roll, 1.0);  // counter-clockwise
    cv::Mat rolled;
    cv::warpAffine(fr.image, rolled, m, fr.image.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    std::array<cv::Point2f, 68> truth;
    for (int k = 0; k < 68; ++k) {
      const cv::Point2f p = fr.truth[k];
      truth[k] = {float(m.at<double>(0, 0) * p.x + m.at<double>(0, 1) * p.y + m.at<double>(0, 2)),
                  float(m.at<double>(1, 0) * p.x + m.at<double>(1, 1) * p.y + m.at<double>(1, 2))};
    }
    const auto faces = mesh().detect(rolled);
    ASSERT_EQ(faces.size(), 1u);
    EXPECT_LT(nme(faces[0].points, truth, 17), 0.05);
  }
}

TEST(MeshLandmarker, NoFaceInABlankImage) {
  const cv::Mat wall(480, 640, CV_8UC3, cv::Scalar(90, 110, 120));
  EXPECT_TRUE(mesh().detect(wall).empty());
}

TEST(MeshLandmarker, RejectsImagesItCannotRead) {
  EXPECT_THROW(mesh().detect(cv::Mat()), Error);
  EXPECT_THROW(mesh().detect(cv::Mat(10, 10, CV_32FC3)), Error);
}

}  // namespace
}  // namespace headcast
