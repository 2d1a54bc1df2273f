// The dlib detector on real photos: dlib's example faces (PASCAL VOC pictures, installed
// with libdlib19.1's documentation). They are not copied into the repository because
// the photos' own licences are Flickr's, not dlib's; a test that needs one fails with a
// message saying where it looked.
#include "core/landmarks/landmark_detector.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/landmarks/detector_box.h"

namespace headcast {
namespace {

const std::string kFacesDir = "/usr/share/doc/libdlib19.1/examples/faces";

// The example picture, or a failure naming the missing file (never a silent skip).
cv::Mat example(const std::string& name) {
  const std::string path = kFacesDir + "/" + name;
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (img.empty())
    ADD_FAILURE() << "test photo missing: " << path
                  << " (installed by libdlib19.1, a dependency of libdlib-dev; a Docker image "
                     "may drop /usr/share/doc: see /etc/dpkg/dpkg.cfg.d/)";
  return img;
}

LandmarkDetector& detector() {
  static const std::unique_ptr<LandmarkDetector> d = make_dlib_landmark_detector();
  return *d;
}

std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "headcast_landmark_tests";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// Faces and landmarks of one image from dlib's testing_with_face_landmarks.xml, whose
// points are that model's own output in dlib's pixel-index coordinates.
struct ReferenceFace {
  cv::Rect2f box;
  std::vector<cv::Point2f> points;
};
std::vector<ReferenceFace> reference_faces(const std::string& image_name) {
  std::ifstream in(kFacesDir + "/testing_with_face_landmarks.xml");
  std::vector<ReferenceFace> faces;
  const std::regex image_re("<image file='([^']+)'"), box_re(
      "<box top='(-?\\d+)' left='(-?\\d+)' width='(\\d+)' height='(\\d+)'"),
      part_re("<part name='\\d+' x='(-?\\d+)' y='(-?\\d+)'");
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_search(line, m, image_re)) inside = m[1] == image_name;
    if (!inside) continue;
    if (std::regex_search(line, m, box_re))
      faces.push_back({cv::Rect2f(std::stof(m[2]), std::stof(m[1]), std::stof(m[3]),
                                  std::stof(m[4])),
                       {}});
    else if (std::regex_search(line, m, part_re) && !faces.empty())
      faces.back().points.emplace_back(std::stof(m[1]), std::stof(m[2]));
  }
  return faces;
}

TEST(DlibLandmarkDetector, FindsTheFacesWithTheirPointsInTheBox) {
  const cv::Mat img = example("2008_002470.jpg");
  if (img.empty()) return;
  const auto faces = detector().detect(img);
  ASSERT_EQ(faces.size(), 6u);
  for (const FaceLandmarks& f : faces) {
    EXPECT_GT(f.detector_score, 0);
    EXPECT_GT(f.box.width, 30);
    // dlib's box is tight around brows to lips: the chin and jaw ends may stick out a
    // little, so "inside" allows a margin of 20% of the box size.
    const float mx = 0.2f * f.box.width, my = 0.2f * f.box.height;
    const cv::Rect2f loose(f.box.x - mx, f.box.y - my, f.box.width + 2 * mx, f.box.height + 2 * my);
    int strictly_inside = 0;
    for (const cv::Point2f& p : f.points) {
      EXPECT_TRUE(loose.contains(p)) << p << " outside " << f.box;
      strictly_inside += f.box.contains(p);
    }
    EXPECT_GE(strictly_inside, 50);
    // iBUG order: right eye (37-42) on the image's left of the left eye (43-48), nose tip
    // (31) below the eyes and above the mouth (52 upper lip).
    EXPECT_LT(f.points[36].x, f.points[45].x);
    EXPECT_GT(f.points[30].y, f.points[36].y);
    EXPECT_LT(f.points[30].y, f.points[51].y);
  }
}

TEST(DlibLandmarkDetector, FitReproducesDlibsReferenceOutputInCornerOriginPixels) {
  // The reference boxes are the dataset's own; fitted in them, our wrapper must give
  // dlib's points shifted by half a pixel (pixel index -> corner origin).
  const cv::Mat img = example("2008_002470.jpg");
  if (img.empty()) return;
  const auto ref = reference_faces("2008_002470.jpg");
  ASSERT_EQ(ref.size(), 6u) << "cannot parse " << kFacesDir << "/testing_with_face_landmarks.xml";
  const auto faces = detector().detect(img);
  for (const ReferenceFace& r : ref) {
    ASSERT_EQ(r.points.size(), 68u);
    const FaceLandmarks fitted = detector().fit(img, r.box);
    EXPECT_EQ(fitted.box, r.box);
    double worst = 0;
    for (int i = 0; i < 68; ++i)
      worst = std::max(worst, cv::norm(fitted.points[i] - (r.points[i] + cv::Point2f(0.5f, 0.5f))));
    // JPEG decoders may differ by a grey level; that can move a point by a pixel.
    EXPECT_LE(worst, 1.5) << "face at " << r.box;
    // The detector finds the same faces (its boxes are not the dataset's).
    double best_iou = 0;
    for (const FaceLandmarks& f : faces) best_iou = std::max(best_iou, iou(f.box, r.box));
    EXPECT_GT(best_iou, 0.6) << r.box;
  }
}

TEST(DlibLandmarkDetector, ThePackedPredictorGivesDlibsOwnPredictorsPoints) {
  // The detector runs dlib's model through its own packed trees; dlib's shape_predictor on
  // the same image and box is the reference, point for point: the same arithmetic in the
  // same order must give the same (integer) pixels. Boxes: the dataset's six, and each
  // moved and scaled, so the cascades take other leaves.
  const cv::Mat img = example("2008_002470.jpg");
  if (img.empty()) return;
  std::vector<cv::Rect2f> boxes;
  for (const ReferenceFace& r : reference_faces("2008_002470.jpg")) {
    boxes.push_back(r.box);
    boxes.emplace_back(r.box.x + 0.1f * r.box.width, r.box.y - 0.07f * r.box.height,
                       1.2f * r.box.width, 1.15f * r.box.height);
  }
  ASSERT_EQ(boxes.size(), 12u);
  const cv::Mat second = example("2009_004587.jpg");
  if (second.empty()) return;
  std::vector<cv::Rect2f> second_boxes;
  for (const FaceLandmarks& f : detector().detect(second)) second_boxes.push_back(f.box);
  ASSERT_FALSE(second_boxes.empty()) << "no face found in the second photo";
  for (const auto& [image, list] : {std::pair{img, boxes}, std::pair{second, second_boxes}}) {
    const std::vector<Landmarks2d> reference = fit_with_dlibs_own_predictor(image, list);
    ASSERT_EQ(reference.size(), list.size());
    for (size_t b = 0; b < list.size(); ++b) {
      const FaceLandmarks packed = detector().fit(image, list[b]);
      for (int i = 0; i < 68; ++i)
        EXPECT_EQ(packed.points[i], reference[b][i]) << "box " << list[b] << ", point " << i + 1;
    }
  }
}

TEST(DlibLandmarkDetector, ReturnsSeveralFacesLargestFirst) {
  const cv::Mat img = example("bald_guys.jpg");
  if (img.empty()) return;
  const auto faces = detector().detect(img);
  EXPECT_GE(faces.size(), 20u);
  for (size_t i = 1; i < faces.size(); ++i) EXPECT_GE(faces[i - 1].box.area(), faces[i].box.area());
}

TEST(DlibLandmarkDetector, LargestFirstOnAComposedImage) {
  // The same photo at full size beside a half-size copy: the full-size faces come first.
  const cv::Mat img = example("2008_002470.jpg");
  if (img.empty()) return;
  cv::Mat big(img.rows, img.cols + img.cols / 2, CV_8UC3, cv::Scalar::all(0));
  img.copyTo(big(cv::Rect(0, 0, img.cols, img.rows)));
  cv::Mat half;
  cv::resize(img, half, {}, 0.5, 0.5, cv::INTER_AREA);
  half.copyTo(big(cv::Rect(img.cols, 0, half.cols, half.rows)));
  const auto faces = detector().detect(big);
  ASSERT_GE(faces.size(), 6u);
  for (size_t i = 0; i < 6; ++i) EXPECT_LT(faces[i].box.x, img.cols) << "face " << i;
  for (size_t i = 1; i < faces.size(); ++i) EXPECT_GE(faces[i - 1].box.area(), faces[i].box.area());
}

TEST(DlibLandmarkDetector, NoFaceGivesAnEmptyList) {
  const cv::Mat dogs = example("dogs.jpg");
  if (!dogs.empty()) {
    EXPECT_TRUE(detector().detect(dogs).empty());
  }
  EXPECT_TRUE(detector().detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar(40, 90, 200))).empty());
  EXPECT_TRUE(detector().detect(cv::Mat(8, 8, CV_8UC1, cv::Scalar(0))).empty());
}

TEST(DlibLandmarkDetector, AcceptsGrayAndBgraAndNonContiguousImages) {
  const cv::Mat img = example("2008_002470.jpg");
  if (img.empty()) return;
  const auto bgr = detector().detect(img);
  cv::Mat gray, bgra;
  cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(img, bgra, cv::COLOR_BGR2BGRA);
  EXPECT_EQ(detector().detect(gray).size(), bgr.size());
  const auto from_bgra = detector().detect(bgra);
  ASSERT_EQ(from_bgra.size(), bgr.size());
  EXPECT_EQ(from_bgra[0].points, bgr[0].points);
  // A region of interest shares its parent's rows: no copy, and offsets are the ROI's.
  const cv::Rect roi(200, 120, 200, 160);
  const auto in_roi = detector().detect(img(roi));
  ASSERT_FALSE(in_roi.empty());
  EXPECT_NEAR(in_roi[0].box.x + roi.x, bgr[0].box.x, 2.0);
}

TEST(DlibLandmarkDetector, FitInTheDetectedBoxReproducesTheDetection) {
  const cv::Mat img = example("2008_002470.jpg");
  if (img.empty()) return;
  const auto faces = detector().detect(img);
  ASSERT_FALSE(faces.empty());
  const FaceLandmarks fitted = detector().fit(img, faces[0].box);
  EXPECT_EQ(fitted.box, faces[0].box);
  EXPECT_EQ(fitted.points, faces[0].points);
  EXPECT_EQ(fitted.detector_score, 0);
  // A box partly outside the image is fitted without reading outside it.
  EXPECT_NO_THROW(detector().fit(img, cv::Rect2f(-40, -40, 100, 100)));
  EXPECT_THROW(detector().fit(img, cv::Rect2f(10, 10, 0, 50)), Error);
}

TEST(DlibLandmarkDetector, RejectsImagesItCannotRead) {
  EXPECT_THROW(detector().detect(cv::Mat()), Error);
  EXPECT_THROW(detector().detect(cv::Mat(100, 100, CV_32FC3)), Error);
  EXPECT_THROW(detector().detect(cv::Mat(100, 100, CV_16UC1)), Error);
  EXPECT_THROW(detector().detect(cv::Mat(100, 100, CV_8UC2)), Error);
  EXPECT_THROW(detector().fit(cv::Mat(), cv::Rect2f(0, 0, 10, 10)), Error);
}

void expect_error_naming(const std::string& path, const std::string& what) {
  try {
    make_dlib_landmark_detector(path);
    ADD_FAILURE() << "no error for " << path;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
}

TEST(DlibLandmarkDetector, ModelErrorsNameTheFile) {
  expect_error_naming("/nonexistent/shape_predictor.dat", "not found");
  const std::string empty = temp_path("empty.dat");
  std::ofstream(empty, std::ios::binary).close();
  expect_error_naming(empty, "corrupt");
  const std::string text = temp_path("text.dat");
  std::ofstream(text) << "this is not a shape predictor\n";
  expect_error_naming(text, "corrupt");
  // The first megabyte of the real model: a valid start, then the data runs out.
  const std::string truncated = temp_path("truncated.dat");
  {
    std::ifstream in(default_landmark_model_path(), std::ios::binary);
    std::string head(1 << 20, '\0');
    in.read(head.data(), std::streamsize(head.size()));
    std::ofstream(truncated, std::ios::binary) << head;
  }
  expect_error_naming(truncated, "corrupt");
  expect_error_naming(std::filesystem::temp_directory_path().string(), "not found");
}

TEST(DlibLandmarkDetector, EnvironmentVariableChoosesTheDefaultModel) {
  const char* old = std::getenv("HEADCAST_LANDMARK_MODEL");
  const std::string saved = old != nullptr ? old : "";
  setenv("HEADCAST_LANDMARK_MODEL", "/nonexistent/from_env.dat", 1);
  EXPECT_EQ(default_landmark_model_path(), "/nonexistent/from_env.dat");
  try {
    make_dlib_landmark_detector();
    ADD_FAILURE() << "the model named by HEADCAST_LANDMARK_MODEL was not used";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("from_env.dat"), std::string::npos) << e.what();
  }
  if (old != nullptr)
    setenv("HEADCAST_LANDMARK_MODEL", saved.c_str(), 1);
  else
    unsetenv("HEADCAST_LANDMARK_MODEL");
  EXPECT_EQ(default_landmark_model_path(),
            old != nullptr ? saved : "/usr/share/dlib/shape_predictor_68_face_landmarks.dat");
}

}  // namespace
}  // namespace headcast
