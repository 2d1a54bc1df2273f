// The only translation unit that includes dlib (its headers are heavy and its model's
// licence is restrictive; see landmark_detector.h).
#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/landmarks/landmark_detector.h"

namespace headcast {
namespace {

constexpr const char* kSystemModel = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
// HOG finds faces down to about 80x80 px; below this short side, faces in typical photos
// are smaller than that, so the image is upsampled once (4x the pixels, ~4x the time).
constexpr int kUpsampleBelowShortSide = 400;

// dlib rectangles are inclusive pixel indices; ours are corner-origin extents.
cv::Rect2f to_cv(const dlib::rectangle& r) {
  return {float(r.left()), float(r.top()), float(r.width()), float(r.height())};
}
dlib::rectangle to_dlib(const cv::Rect2f& b) {
  const long left = std::lround(b.x), top = std::lround(b.y);
  const long right = std::lround(b.x + b.width) - 1, bottom = std::lround(b.y + b.height) - 1;
  return {left, top, std::max(left, right), std::max(top, bottom)};
}

// `hint` says how the user can fix a missing default model.
dlib::shape_predictor load_shape_predictor(const std::string& path, const std::string& hint) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error("landmark model not found: " + path + hint);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read landmark model: " + path);
  dlib::shape_predictor sp;
  try {
    dlib::deserialize(sp, in);
  } catch (const std::exception&) {
    // serialization_error for a wrong format; bad_alloc when garbage reads as a huge size.
    throw Error("landmark model is corrupt or not a dlib shape predictor: " + path);
  }
  if (sp.num_parts() != 68)
    throw Error("landmark model has " + std::to_string(sp.num_parts()) +
                " points, expected 68: " + path);
  return sp;
}

class DlibLandmarkDetector final : public LandmarkDetector {
 public:
  DlibLandmarkDetector(const std::string& path, const std::string& hint)
      : predictor_(load_shape_predictor(path, hint)),
        detector_(dlib::get_frontal_face_detector()) {}

  std::vector<FaceLandmarks> detect(const cv::Mat& image) override {
    const cv::Mat img = checked(image);
    if (img.channels() == 1) return detect_in(dlib::cv_image<unsigned char>(img));
    return detect_in(dlib::cv_image<dlib::bgr_pixel>(img));
  }

  FaceLandmarks fit(const cv::Mat& image, const cv::Rect2f& box) override {
    const cv::Mat img = checked(image);
    if (!(box.width >= 1 && box.height >= 1))
      throw Error("face box must be at least 1x1 pixel");
    if (img.channels() == 1) return fit_in(dlib::cv_image<unsigned char>(img), to_dlib(box), 0);
    return fit_in(dlib::cv_image<dlib::bgr_pixel>(img), to_dlib(box), 0);
  }

 private:
  // Gray and BGR are wrapped without a copy; BGRA (e.g. PNG with alpha) is converted.
  static cv::Mat checked(const cv::Mat& image) {
    if (image.empty()) throw Error("cannot find faces in an empty image");
    if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 &&
                                   image.channels() != 4))
      throw Error("landmark detection needs an 8-bit gray, BGR or BGRA image (got OpenCV type " +
                  std::to_string(image.type()) + ")");
    if (image.channels() != 4) return image;
    cv::Mat bgr;
    cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
    return bgr;
  }

  template <typename Image>
  std::vector<FaceLandmarks> detect_in(const Image& img) {
    std::vector<dlib::rect_detection> dets;
    if (std::min(dlib::num_rows(img), dlib::num_columns(img)) < kUpsampleBelowShortSide) {
      dlib::array2d<typename dlib::image_traits<Image>::pixel_type> up;
      dlib::pyramid_down<2> pyr;
      dlib::pyramid_up(img, up, pyr);
      detector_(up, dets);
      for (auto& d : dets) {
        const dlib::drectangle r = pyr.rect_down(dlib::drectangle(d.rect));
        d.rect = dlib::rectangle(std::lround(r.left()), std::lround(r.top()),
                                 std::lround(r.right()), std::lround(r.bottom()));
      }
    } else {
      detector_(img, dets);
    }
    // The points are fitted in the original image: no interpolated pixels, same scale.
    std::vector<FaceLandmarks> faces;
    faces.reserve(dets.size());
    for (const auto& d : dets) {
      faces.push_back(fit_in(img, d.rect, d.detection_confidence));
      // HOG's SVM margin: 0 at dlib's threshold, about 1 to 3 for clear faces.
      faces.back().confidence = 1 / (1 + std::exp(-d.detection_confidence));
    }
    std::stable_sort(faces.begin(), faces.end(), [](const FaceLandmarks& a, const FaceLandmarks& b) {
      return a.box.area() > b.box.area();
    });
    return faces;
  }

  template <typename Image>
  FaceLandmarks fit_in(const Image& img, const dlib::rectangle& rect, double score) const {
    const dlib::full_object_detection shape = predictor_(img, rect);
    FaceLandmarks f;
    f.box = to_cv(rect);
    f.detector_score = score;
    // dlib's points are integer pixel indices, i.e. pixel centres.
    for (int i = 0; i < 68; ++i)
      f.points[i] = {float(shape.part(i).x()) + 0.5f, float(shape.part(i).y()) + 0.5f};
    return f;
  }

  dlib::shape_predictor predictor_;        // const use only: could be shared
  dlib::frontal_face_detector detector_;   // keeps scratch state: one thread at a time
};

}  // namespace

std::string default_landmark_model_path() {
  const char* env = std::getenv("HEADCAST_LANDMARK_MODEL");
  if (env != nullptr && *env != '\0') return env;
  return kSystemModel;
}

std::unique_ptr<LandmarkDetector> make_dlib_landmark_detector(const std::string& model_path) {
  if (!model_path.empty()) return std::make_unique<DlibLandmarkDetector>(model_path, "");
  return std::make_unique<DlibLandmarkDetector>(
      default_landmark_model_path(), " (install libdlib-data or set HEADCAST_LANDMARK_MODEL)");
}

}  // namespace headcast
