#include "tests/core/tracking/tracking_support.h"

#include <filesystem>
#include <random>

#include <opencv2/videoio.hpp>

#include "core/common/error.h"

namespace headcast::testing {
namespace {

LandmarkDetector& dlib_detector() {
  static const std::unique_ptr<LandmarkDetector> d = make_dlib_landmark_detector();
  return *d;
}

}  // namespace

const FaceModel& ict_model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

const LandmarkModelPoints& neutral_points() {
  static const LandmarkModelPoints p = LandmarkModelPoints::from_model(ict_model());
  return p;
}

std::vector<FaceLandmarks> SharedDetector::detect(const cv::Mat& image) {
  if (detect_calls_ != nullptr) ++*detect_calls_;
  return dlib_detector().detect(image);
}

FaceLandmarks SharedDetector::fit(const cv::Mat& image, const cv::Rect2f& box) {
  return dlib_detector().fit(image, box);
}

FaceTracker make_tracker(const TrackerParams& params, int* detect_calls) {
  return FaceTracker(std::make_unique<SharedDetector>(detect_calls), neutral_points(), params);
}

TempDir::TempDir() {
  std::random_device rd;
  path_ = (std::filesystem::temp_directory_path() /
           ("headcast_tracking_" + std::to_string(rd()) + std::to_string(rd())))
              .string();
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::vector<HeadTurnFrame> write_head_turn_video(const std::string& path, const HeadTurnScript& script,
                                                 const SyntheticSubject& subject, int quality) {
  const cv::Size size(subject.setup().width, subject.setup().height);
  cv::VideoWriter writer(path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                         script.fps, size);
  if (!writer.isOpened()) throw Error("cannot write test video " + path);
  writer.set(cv::VIDEOWRITER_PROP_QUALITY, quality);
  const std::vector<HeadTurnFrame> frames = head_turn_frames(script);
  for (const HeadTurnFrame& f : frames) writer.write(subject.render(f.rotation).image);
  return frames;
}

cv::Mat composite(const cv::Mat& base, const cv::Mat& top, const cv::Vec3b& background) {
  cv::Mat out = base.clone();
  for (int y = 0; y < top.rows; ++y)
    for (int x = 0; x < top.cols; ++x)
      if (top.at<cv::Vec3b>(y, x) != background) out.at<cv::Vec3b>(y, x) = top.at<cv::Vec3b>(y, x);
  return out;
}

cv::Rect2f points_box(const Landmarks2d& p) {
  float x0 = p[0].x, x1 = x0, y0 = p[0].y, y1 = y0;
  for (const cv::Point2f& q : p) {
    x0 = std::min(x0, q.x), x1 = std::max(x1, q.x);
    y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

double mean_point_error(const Landmarks2d& a, const Landmarks2d& b) {
  double e = 0;
  for (int i = 0; i < 68; ++i) e += cv::norm(a[i] - b[i]);
  return e / 68;
}

}  // namespace headcast::testing
