#pragma once
// Shared by the tracking tests: one loaded dlib model for all trackers (loading it takes
// ~0.5 s), the ICT model, the synthetic subject written as a video exactly as
// tools/make_head_turn_video writes it, and a temporary folder.
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/landmarks/head_pose.h"
#include "core/landmarks/landmark_detector.h"
#include "core/model/face_model.h"
#include "core/tracking/face_tracker.h"
#include "tools/eval/synthetic_head_turn.h"

namespace headcast::testing {

const FaceModel& ict_model();
const LandmarkModelPoints& neutral_points();

// A LandmarkDetector that forwards to the one shared dlib instance and counts the calls.
class SharedDetector final : public LandmarkDetector {
 public:
  explicit SharedDetector(int* detect_calls = nullptr) : detect_calls_(detect_calls) {}
  std::vector<FaceLandmarks> detect(const cv::Mat& image) override;
  FaceLandmarks fit(const cv::Mat& image, const cv::Rect2f& box) override;

 private:
  int* detect_calls_;
};

FaceTracker make_tracker(const TrackerParams& params = {}, int* detect_calls = nullptr);

class TempDir {
 public:
  TempDir();
  ~TempDir();
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Writes the script's frames of `subject` as an MJPG .avi with OpenCV's own muxer (what
// make_head_turn_video does for .avi) and returns the true pose of every frame.
std::vector<HeadTurnFrame> write_head_turn_video(const std::string& path, const HeadTurnScript& script,
                                                 const SyntheticSubject& subject, int quality = 80);

// `top` drawn over `base` wherever `top` is not the background colour.
cv::Mat composite(const cv::Mat& base, const cv::Mat& top, const cv::Vec3b& background);

// The bounding box of 68 points.
cv::Rect2f points_box(const Landmarks2d& points);
double mean_point_error(const Landmarks2d& a, const Landmarks2d& b);

}  // namespace headcast::testing
