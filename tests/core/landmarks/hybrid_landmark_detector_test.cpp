// The `hybrid` landmarker (the mesh landmarker finds and follows the face and gives the 468
// points; dlib's shape predictor the 68, in the box a dlib detection would have had) against
// the exact landmarks of the bundled head-turn video (data/samples/head_turn.json) and
// dlib's own detection of the bundled photo.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/common/error.h"
#include "core/landmarks/detector_box.h"
#include "core/landmarks/landmarker.h"
#include "tests/core/landmarks/head_turn_truth.h"

namespace headcast {
namespace {

const std::string kData = HEADCAST_TEST_DATA_DIR;

using testing::head_turn_frames;
using testing::median;
using testing::nme;
using Frame = testing::HeadTurnFrame;

LandmarkDetector& hybrid() {
  static const std::unique_ptr<LandmarkDetector> d = make_landmark_detector(Landmarker::kHybrid);
  return *d;
}

TEST(Landmarker, EveryNameParsesBackAndTheHelpNamesIt) {
  ASSERT_EQ(landmarker_names().size(), 3u);
  for (const std::string& name : landmarker_names()) {
    EXPECT_EQ(landmarker_name(parse_landmarker(name)), name);
    EXPECT_NE(std::string(landmarker_help()).find(name), std::string::npos) << name;
  }
  EXPECT_EQ(parse_landmarker("hybrid"), Landmarker::kHybrid);
  try {
    parse_landmarker("Hybrid");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("hybrid"), std::string::npos) << e.what();
  }
}

TEST(HybridLandmarker, MissingDlibModelNamesTheFile) {
  try {
    make_hybrid_landmark_detector("/nonexistent/predictor.dat");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/predictor.dat"), std::string::npos)
        << e.what();
  }
}

// The box it gives dlib's predictor is the one dlib's own detector finds, so the predictor
// sees the face as it was trained to, and the points agree with dlib's.
TEST(HybridLandmarker, GivesDlibThePointsAndTheBoxDlibWouldHave) {
  const cv::Mat photo = cv::imread(kData + "/samples/frontal.jpg");
  ASSERT_FALSE(photo.empty());
  const auto faces = hybrid().detect(photo);
  ASSERT_EQ(faces.size(), 1u);
  EXPECT_EQ(faces[0].mesh468.size(), 468u);
  EXPECT_GT(faces[0].confidence, 0.9) << "the mesh network's face presence";
  const auto d = make_landmark_detector(Landmarker::kDlib)->detect(photo);
  ASSERT_EQ(d.size(), 1u);
  const double box_iou = iou(faces[0].box, d[0].box);
  std::array<cv::Point2f, 68> dlib_points;
  std::copy(d[0].points.begin(), d[0].points.end(), dlib_points.begin());
  const double vs_dlib = nme(faces[0].points, dlib_points);
  std::printf("box IoU with dlib's %.3f, NME against dlib's points %.4f\n", box_iou, vs_dlib);
  EXPECT_GT(box_iou, 0.88);   // measured 0.945
  EXPECT_LT(vs_dlib, 0.015);  // measured 0.9 %
}

// Whether the jaw points follow the outline of a turned face (the shape fit's contour
// correspondences, core/fitting/jaw_contour.h): dlib's predictor's and so the hybrid's do;
// the mesh's 68 are its face oval, a fixed ring of the network's mesh.
TEST(HybridLandmarker, SaysWhoseJawFollowsTheOutline) {
  const cv::Mat photo = cv::imread(kData + "/samples/frontal.jpg");
  ASSERT_FALSE(photo.empty());
  const auto h = hybrid().detect(photo);
  const auto d = make_landmark_detector(Landmarker::kDlib)->detect(photo);
  const auto m = make_landmark_detector(Landmarker::kMesh)->detect(photo);
  ASSERT_EQ(h.size(), 1u);
  ASSERT_EQ(d.size(), 1u);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_TRUE(h[0].jaw_follows_outline);
  EXPECT_TRUE(d[0].jaw_follows_outline);
  EXPECT_FALSE(m[0].jaw_follows_outline);
  EXPECT_TRUE(hybrid().follow(photo, h[0]).jaw_follows_outline) << "and while it follows";
}

// A group photo (dlib's example, six faces of 34-53 px in 500x375): BlazeFace's short-range
// model finds none of them, dlib's HOG detector all six; the hybrid finds all six and gives
// each the network's 468 points.
TEST(HybridLandmarker, FindsTheSmallFacesOfAGroupPhotoThatOnlyHogFinds) {
  const cv::Mat photo = cv::imread("/usr/share/doc/libdlib19.1/examples/faces/2008_002470.jpg");
  if (photo.empty()) GTEST_SKIP() << "no dlib example photos (libdlib19.1)";
  EXPECT_TRUE(make_landmark_detector(Landmarker::kMesh)->detect(photo).empty());
  const auto dlib = make_landmark_detector(Landmarker::kDlib)->detect(photo);
  const auto faces = hybrid().detect(photo);
  ASSERT_EQ(dlib.size(), 6u);
  ASSERT_EQ(faces.size(), 6u);
  for (size_t i = 0; i < faces.size(); ++i) {
    EXPECT_EQ(faces[i].mesh468.size(), 468u) << i;
    if (i) {
      EXPECT_GE(faces[i - 1].box.area(), faces[i].box.area()) << "largest first";
    }
    // Each is one of dlib's faces.
    double best = 0;
    for (const FaceLandmarks& d : dlib) best = std::max(best, iou(faces[i].box, d.box));
    EXPECT_GT(best, 0.6) << i;
  }
}

TEST(HybridLandmarker, FindsAndFollowsTheHeadTurnWithDlibsAccuracy) {
  const auto frames = head_turn_frames(1);
  if (frames.empty()) GTEST_SKIP() << "no data/samples/head_turn.{avi,json}";
  ASSERT_TRUE(hybrid().follows_own_roi());
  auto dlib = make_landmark_detector(Landmarker::kDlib);
  std::vector<double> detected, followed, dlib_err;
  int found = 0, dlib_found = 0, checked = 0;
  FaceLandmarks f;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (i == 0) {
      const auto faces = hybrid().detect(frames[i].image);
      ASSERT_FALSE(faces.empty());
      f = faces[0];
    } else {
      f = hybrid().follow(frames[i].image, f);
    }
    ASSERT_EQ(f.mesh468.size(), 468u) << "frame " << i;
    followed.push_back(nme(f.points, frames[i].truth));
    if (i % 5) continue;
    ++checked;
    const auto faces = hybrid().detect(frames[i].image);
    if (!faces.empty()) ++found, detected.push_back(nme(faces[0].points, frames[i].truth));
    const auto d = dlib->detect(frames[i].image);
    if (!d.empty()) ++dlib_found, dlib_err.push_back(nme(d[0].points, frames[i].truth));
  }
  std::printf(
      "hybrid: detected %d of %d (dlib %d), NME median detected %.4f, followed %.4f "
      "(max %.4f), dlib %.4f\n",
      found, checked, dlib_found, median(detected), median(followed),
      *std::max_element(followed.begin(), followed.end()), median(dlib_err));
  EXPECT_EQ(found, checked) << "BlazeFace finds the face at every yaw up to 40";
  // Measured 5.8 % detected, 5.7 % followed (max 8.0 %), dlib 5.8 %.
  EXPECT_LT(median(detected), 1.1 * median(dlib_err)) << "dlib's points, dlib's accuracy";
  EXPECT_LT(median(followed), 1.1 * median(dlib_err));
  EXPECT_LT(median(followed), 0.065);
  EXPECT_LT(*std::max_element(followed.begin(), followed.end()), 0.095) << "never loses the face";
}

}  // namespace
}  // namespace headcast
