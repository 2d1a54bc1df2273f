#include "tools/eval/photo_faces.h"

#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>

#include <opencv2/imgcodecs.hpp>

#include "core/common/error.h"
#include "core/landmarks/landmark_detector.h"

namespace headcast::eval {
namespace {

struct Source {
  const char* file;
  int cx, cy;  // centre of the face box in the photo (pixels)
  int size;    // dlib's box side there
};

// Looked at on a montage of all detections >= 80 px (skin tones and ages vary; no glasses,
// no hands over the face). yaw/pitch from estimate_head_pose on the ICT neutral.
constexpr Source kSources[] = {
    {"Tom_Cruise_avp_2014_4.jpg", 262, 510, 447},  // yaw -3
    {"bald_guys.jpg", 861, 901, 180},              // yaw 8, pitch 6
    {"bald_guys.jpg", 1140, 841, 180},             // yaw -7, pitch 6
    {"bald_guys.jpg", 642, 523, 180},              // yaw 10
    {"bald_guys.jpg", 961, 503, 180},              // yaw -6
    {"bald_guys.jpg", 1182, 1149, 150},            // yaw -7, pitch 7
    {"2008_001009.jpg", 171, 251, 90},             // yaw -9, roll 11
    {"2009_004587.jpg", 194, 89, 88},              // yaw 13, pitch -9
};
constexpr int kNumSources = sizeof(kSources) / sizeof(kSources[0]);

PhotoFace load(int i, LandmarkDetector& detector) {
  const Source& s = kSources[i];
  const std::string path = photos_dir() + "/" + s.file;
  const cv::Mat photo = cv::imread(path, cv::IMREAD_COLOR);
  if (photo.empty())
    throw Error(
        "eval photo missing: " + path +
        " (installed by libdlib19.1, a dependency of libdlib-dev; or set HEADCAST_EVAL_PHOTOS)");
  const int half = static_cast<int>(1.2 * s.size);
  const cv::Rect crop = cv::Rect(s.cx - half, s.cy - half, 2 * half, 2 * half) &
                        cv::Rect(0, 0, photo.cols, photo.rows);
  PhotoFace out;
  out.name = std::string(s.file) + "@" + std::to_string(s.cx) + "," + std::to_string(s.cy);
  out.image = photo(crop).clone();
  const cv::Point2f centre(float(s.cx - crop.x), float(s.cy - crop.y));
  const std::vector<FaceLandmarks> faces = detector.detect(out.image);
  const FaceLandmarks* best = nullptr;
  double best_d = 0;
  for (const FaceLandmarks& f : faces) {
    const cv::Point2f c(f.box.x + 0.5f * f.box.width, f.box.y + 0.5f * f.box.height);
    const double d = cv::norm(c - centre);
    if (!best || d < best_d) best = &f, best_d = d;
  }
  if (!best || best_d > 0.3 * s.size || std::abs(best->box.width / s.size - 1) > 0.4)
    throw Error("eval photo " + out.name + ": the detector did not find the expected face");
  out.landmarks = best->points;
  return out;
}

}  // namespace

int num_photo_faces() { return kNumSources; }

std::string photos_dir() {
  const char* env = std::getenv("HEADCAST_EVAL_PHOTOS");
  return env && *env ? env : "/usr/share/doc/libdlib19.1/examples/faces";
}

const PhotoFace& photo_face(int i, LandmarkDetector& detector) {
  if (i < 0 || i >= kNumSources)
    throw Error("eval photo " + std::to_string(i) + " does not exist (there are " +
                std::to_string(kNumSources) + ")");
  static std::mutex mutex;
  static std::map<int, PhotoFace> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(i);
  if (it == cache.end()) it = cache.emplace(i, load(i, detector)).first;
  return it->second;
}

}  // namespace headcast::eval
