// The `mesh` landmarker: MediaPipe's BlazeFace finds faces, the 468-point network places
// the points in a rotated ROI, and the 68 iBUG points are taken from the 468 by
// mesh_ibug68.h. As in MediaPipe's face_mesh graph, a detection's ROI is refined once
// from the points it gave (the detection's box is coarser than the points' own), and a
// video is followed by the ROI of the previous frame's points (follow()).
#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/common/paths.h"
#include "core/landmarks/blazeface.h"
#include "core/landmarks/face_mesh.h"
#include "core/landmarks/landmarker.h"
#include "core/landmarks/mesh_ibug68.h"

namespace headcast {
namespace {

// A detection whose ROI the network says holds no face is dropped.
constexpr float kMinPresence = 0.5f;

class MeshLandmarkDetector final : public LandmarkDetector {
 public:
  explicit MeshLandmarkDetector(const std::string& dir)
      : detector_(dir + "/face_detection_short_range.onnx"), mesh_(dir + "/face_landmark.onnx") {}

  std::vector<FaceLandmarks> detect(const cv::Mat& image) override {
    const cv::Mat bgr = checked(image);
    std::vector<FaceLandmarks> faces;
    for (const FaceDetection& d : detector_.detect(bgr)) {
      FaceLandmarks f = refined(bgr, roi_from_detection(d));
      if (f.confidence < kMinPresence) continue;
      f.box = d.box;
      f.detector_score = d.score;
      faces.push_back(std::move(f));
    }
    std::stable_sort(
        faces.begin(), faces.end(),
        [](const FaceLandmarks& a, const FaceLandmarks& b) { return a.box.area() > b.box.area(); });
    return faces;
  }

  FaceLandmarks fit(const cv::Mat& image, const cv::Rect2f& box) override {
    const cv::Mat bgr = checked(image);
    if (!(box.width >= 1 && box.height >= 1)) throw Error("face box must be at least 1x1 pixel");
    // The box as a BlazeFace box, upright (no keypoints to say the roll).
    FaceRoi roi;
    roi.centre = {box.x + box.width / 2, box.y + box.height / 2};
    roi.size = 1.5f * std::max(box.width, box.height);
    FaceLandmarks f = refined(bgr, roi);
    f.box = box;
    return f;
  }

  bool follows_own_roi() const override { return true; }

  FaceLandmarks follow(const cv::Mat& image, const FaceLandmarks& previous) override {
    if (previous.mesh468.size() != 468) return fit(image, previous.box);
    std::array<cv::Point3f, 468> prev;
    std::copy(previous.mesh468.begin(), previous.mesh468.end(), prev.begin());
    const FaceRoi roi = roi_from_mesh(prev);
    FaceLandmarks f = to_landmarks(mesh_.run(checked(image), roi));
    f.box = roi.bounds();
    return f;
  }

 private:
  static cv::Mat checked(const cv::Mat& image) {
    if (image.empty()) throw Error("cannot find faces in an empty image");
    if (image.depth() != CV_8U ||
        (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
      throw Error("landmark detection needs an 8-bit gray, BGR or BGRA image (got OpenCV type " +
                  std::to_string(image.type()) + ")");
    if (image.channels() == 3) return image;
    cv::Mat bgr;
    cv::cvtColor(image, bgr, image.channels() == 1 ? cv::COLOR_GRAY2BGR : cv::COLOR_BGRA2BGR);
    return bgr;
  }

  FaceLandmarks refined(const cv::Mat& bgr, const FaceRoi& first) {
    const FaceMesh coarse = mesh_.run(bgr, first);
    if (coarse.presence < kMinPresence) return to_landmarks(coarse);
    return to_landmarks(mesh_.run(bgr, roi_from_mesh(coarse.points)));
  }

  static FaceLandmarks to_landmarks(const FaceMesh& m) {
    FaceLandmarks f;
    f.box = m.roi.bounds();
    f.confidence = m.presence;
    f.jaw_follows_outline = false;  // the face oval is a fixed ring of the network's mesh
    f.mesh468.assign(m.points.begin(), m.points.end());
    for (int i = 0; i < 68; ++i) {
      const cv::Point3f& p = m.points[kMeshToIbug68[i]];
      f.points[i] = {p.x, p.y};
    }
    return f;
  }

  BlazeFace detector_;
  FaceMeshNetwork mesh_;
};

}  // namespace

std::unique_ptr<LandmarkDetector> make_mesh_landmark_detector(const std::string& model_dir) {
  return std::make_unique<MeshLandmarkDetector>(model_dir.empty() ? data_path("mediapipe")
                                                                  : model_dir);
}

}  // namespace headcast
