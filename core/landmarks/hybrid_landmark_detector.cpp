// The `hybrid` landmarker: the mesh landmarker finds and follows the face (BlazeFace, which
// finds turned faces dlib's HOG detector misses, and MediaPipe's region-of-interest
// tracking) and gives the 468 points, from which the pose is solved; dlib's shape predictor
// then places the 68 iBUG points in the box a dlib detection would have had, because the
// fits' noise model was measured on dlib's points and they carry more identity than the
// mesh's own 68 (docs/EVALUATION.md).
//
// The box: detector_box_from_extent (core/landmarks/detector_box.h) of the mesh's 68 points,
// each frame afresh, so it cannot drift.
#include <algorithm>
#include <memory>

#include "core/common/error.h"
#include "core/landmarks/detector_box.h"
#include "core/landmarks/landmarker.h"

namespace headcast {
namespace {

// A HOG box overlapping a mesh face's box by more than this (intersection over union) is
// the same face. The network's face presence below which its points in a HOG box are not
// taken (the mesh landmarker's own threshold).
constexpr double kSameFace = 0.3;
constexpr double kMinPresence = 0.5;

class HybridLandmarkDetector final : public LandmarkDetector {
 public:
  HybridLandmarkDetector(std::unique_ptr<LandmarkDetector> mesh,
                         std::unique_ptr<LandmarkDetector> points)
      : mesh_(std::move(mesh)), points_(std::move(points)) {}

  // BlazeFace's faces, and those only dlib's HOG detector finds: BlazeFace (short range)
  // misses faces under about a tenth of the image (a group photo), HOG misses turned
  // ones. A HOG face gets the 468 points from the network in its box where the network
  // sees a face there; else it keeps dlib's detection as it is.
  std::vector<FaceLandmarks> detect(const cv::Mat& image) override {
    std::vector<FaceLandmarks> faces = mesh_->detect(image);
    for (FaceLandmarks& f : faces) with_dlib_points(image, f);
    const size_t from_mesh = faces.size();
    for (FaceLandmarks& d : points_->detect(image)) {
      const bool seen =
          std::any_of(faces.begin(), faces.begin() + from_mesh,
                      [&](const FaceLandmarks& f) { return iou(f.box, d.box) > kSameFace; });
      if (seen) continue;
      FaceLandmarks m = mesh_->fit(image, d.box);
      if (m.confidence >= kMinPresence) {
        with_dlib_points(image, m);
        m.detector_score = d.detector_score;
        faces.push_back(std::move(m));
      } else {
        faces.push_back(std::move(d));
      }
    }
    std::stable_sort(
        faces.begin(), faces.end(),
        [](const FaceLandmarks& a, const FaceLandmarks& b) { return a.box.area() > b.box.area(); });
    return faces;
  }

  FaceLandmarks fit(const cv::Mat& image, const cv::Rect2f& box) override {
    FaceLandmarks f = mesh_->fit(image, box);
    with_dlib_points(image, f);
    return f;
  }

  bool follows_own_roi() const override { return true; }

  FaceLandmarks follow(const cv::Mat& image, const FaceLandmarks& previous) override {
    FaceLandmarks f = mesh_->follow(image, previous);
    with_dlib_points(image, f);
    return f;
  }

 private:
  // The mesh's own 68 points give way to dlib's; the rest (468 points, presence, the
  // detector's score) stay the mesh's. The box becomes the one dlib was given.
  void with_dlib_points(const cv::Mat& image, FaceLandmarks& f) {
    const cv::Rect2f box = detector_box_from_extent(f.points);
    if (!(box.width >= 1 && box.height >= 1)) return;  // keep the mesh's points
    FaceLandmarks d = points_->fit(image, box);
    f.points = d.points;
    f.jaw_follows_outline = d.jaw_follows_outline;
    f.box = box;
  }

  std::unique_ptr<LandmarkDetector> mesh_, points_;
};

}  // namespace

std::unique_ptr<LandmarkDetector> make_hybrid_landmark_detector(
    const std::string& dlib_model_path) {
  return std::make_unique<HybridLandmarkDetector>(make_mesh_landmark_detector(),
                                                  make_dlib_landmark_detector(dlib_model_path));
}

}  // namespace headcast
