// The only translation unit that includes dlib (its headers are heavy and its model's
// licence is restrictive; see landmark_detector.h).
#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <type_traits>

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

// dlib's shape predictor (Kazemi and Sullivan's cascade of regression forests) with its
// trees packed for the cache. dlib keeps every tree's splits and each of its leaves' 136
// floats in separate heap blocks; one fit reads 15 cascades x 500 trees' leaves, ~4 MB
// scattered over the 130 MB of leaves, and waited on memory for most of its ~2.5 ms (perf:
// the leaf add and the split's pixel load). Packed, a cascade's splits are one array, its
// leaves another, and each cascade first walks all its trees (the splits fit in L2) and
// then adds their leaves, prefetching a few trees ahead. The arithmetic is dlib's, in
// dlib's order: the points are bit-identical (tests/core/landmarks: parity with dlib's own
// predictor).
class PackedShapePredictor {
 public:
  // The same stream as dlib::deserialize(dlib::shape_predictor&, in) reads.
  static PackedShapePredictor read(std::istream& in) {
    PackedShapePredictor out;
    int version = 0;
    dlib::deserialize(version, in);
    if (version != 1) throw dlib::serialization_error("not a version 1 dlib shape predictor");
    std::vector<std::vector<dlib::impl::regression_tree>> forests;
    dlib::deserialize(out.initial_shape_, in);
    dlib::deserialize(forests, in);
    dlib::deserialize(out.anchor_idx_, in);
    dlib::deserialize(out.deltas_, in);
    const size_t dim = static_cast<size_t>(out.initial_shape_.size());
    if (forests.size() != out.anchor_idx_.size() || forests.size() != out.deltas_.size())
      throw dlib::serialization_error("cascades, anchors and deltas differ in number");
    for (size_t c = 0; c < forests.size(); ++c) {
      Cascade k;
      const size_t features = out.deltas_[c].size();
      for (const dlib::impl::regression_tree& t : forests[c]) {
        if (t.leaf_values.size() != t.splits.size() + 1)
          throw dlib::serialization_error("a tree's leaves do not match its splits");
        k.split_begin.push_back(static_cast<uint32_t>(k.splits.size()));
        k.leaf_begin.push_back(static_cast<uint32_t>(k.leaves.size()));
        for (const dlib::impl::split_feature& f : t.splits) {
          if (f.idx1 >= features || f.idx2 >= features || features > 65535)
            throw dlib::serialization_error("a split's pixel is not one of its cascade's");
          k.splits.push_back(
              {static_cast<uint16_t>(f.idx1), static_cast<uint16_t>(f.idx2), f.thresh});
        }
        for (const dlib::matrix<float, 0, 1>& leaf : t.leaf_values) {
          if (static_cast<size_t>(leaf.size()) != dim)
            throw dlib::serialization_error("a leaf is not of the shape's size");
          k.leaves.insert(k.leaves.end(), &leaf(0), &leaf(0) + dim);
        }
      }
      k.split_begin.push_back(static_cast<uint32_t>(k.splits.size()));
      out.cascades_.push_back(std::move(k));
      forests[c].clear();
      forests[c].shrink_to_fit();  // the peak stays near one copy of the leaves
    }
    return out;
  }

  unsigned long num_parts() const { return initial_shape_.size() / 2; }

  // dlib::shape_predictor::operator()(img, rect), step for step.
  template <typename Image>
  dlib::full_object_detection operator()(const Image& img, const dlib::rectangle& rect) const {
    dlib::matrix<float, 0, 1> current = initial_shape_;
    const long dim = current.size();
    std::vector<float> pixels;
    std::vector<const float*> leaf;
    for (size_t c = 0; c < cascades_.size(); ++c) {
      const Cascade& k = cascades_[c];
      dlib::impl::extract_feature_pixel_values(img, rect, current, initial_shape_, anchor_idx_[c],
                                               deltas_[c], pixels);
      const size_t trees = k.leaf_begin.size();
      leaf.resize(trees);
      for (size_t t = 0; t < trees; ++t) {
        const Split* split = k.splits.data() + k.split_begin[t];
        const uint32_t n = k.split_begin[t + 1] - k.split_begin[t];
        uint32_t i = 0;
        while (i < n)
          i = pixels[split[i].idx1] - pixels[split[i].idx2] > split[i].thresh ? 2 * i + 1
                                                                              : 2 * i + 2;
        leaf[t] = k.leaves.data() + k.leaf_begin[t] + static_cast<size_t>(i - n) * dim;
      }
      constexpr size_t kAhead = 4;  // trees: ~4 x 544 bytes in flight
      float* x = &current(0);
      for (size_t t = 0; t < trees; ++t) {
        if (t + kAhead < trees)
          for (long b = 0; b < dim; b += 16) __builtin_prefetch(leaf[t + kAhead] + b);
        const float* v = leaf[t];
        for (long d = 0; d < dim; ++d) x[d] += v[d];
      }
    }
    const dlib::point_transform_affine to_image = dlib::impl::unnormalizing_tform(rect);
    std::vector<dlib::point> parts(current.size() / 2);
    for (size_t i = 0; i < parts.size(); ++i) parts[i] = to_image(dlib::impl::location(current, i));
    return dlib::full_object_detection(rect, parts);
  }

 private:
  struct Split {
    uint16_t idx1, idx2;
    float thresh;
  };
  struct Cascade {
    std::vector<Split> splits;
    std::vector<uint32_t> split_begin;  // per tree, and the end
    std::vector<float> leaves;          // per tree, its leaves' values one after another
    std::vector<uint32_t> leaf_begin;   // per tree: the offset of its first leaf
  };
  dlib::matrix<float, 0, 1> initial_shape_;
  std::vector<std::vector<unsigned long>> anchor_idx_;
  std::vector<std::vector<dlib::vector<float, 2>>> deltas_;
  std::vector<Cascade> cascades_;
};

std::ifstream open_model(const std::string& path, const std::string& hint) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error("landmark model not found: " + path + hint);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read landmark model: " + path);
  return in;
}

// `hint` says how the user can fix a missing default model. Predictor: dlib's
// shape_predictor or PackedShapePredictor.
template <typename Predictor>
Predictor load_shape_predictor(const std::string& path, const std::string& hint) {
  std::ifstream in = open_model(path, hint);
  Predictor sp;
  try {
    if constexpr (std::is_same_v<Predictor, dlib::shape_predictor>)
      dlib::deserialize(sp, in);
    else
      sp = Predictor::read(in);
  } catch (const std::exception&) {
    // serialization_error for a wrong format; bad_alloc when garbage reads as a huge size.
    throw Error("landmark model is corrupt or not a dlib shape predictor: " + path);
  }
  if (sp.num_parts() != 68)
    throw Error("landmark model has " + std::to_string(sp.num_parts()) +
                " points, expected 68: " + path);
  return sp;
}

// dlib's points are integer pixel indices, i.e. pixel centres.
Landmarks2d points_of(const dlib::full_object_detection& shape) {
  Landmarks2d out;
  for (int i = 0; i < static_cast<int>(out.size()); ++i)
    out[i] = {float(shape.part(i).x()) + 0.5f, float(shape.part(i).y()) + 0.5f};
  return out;
}

class DlibLandmarkDetector final : public LandmarkDetector {
 public:
  DlibLandmarkDetector(const std::string& path, const std::string& hint)
      : predictor_(load_shape_predictor<PackedShapePredictor>(path, hint)),
        detector_(dlib::get_frontal_face_detector()) {}

  std::vector<FaceLandmarks> detect(const cv::Mat& image) override {
    const cv::Mat img = checked(image);
    if (img.channels() == 1) return detect_in(dlib::cv_image<unsigned char>(img));
    return detect_in(dlib::cv_image<dlib::bgr_pixel>(img));
  }

  FaceLandmarks fit(const cv::Mat& image, const cv::Rect2f& box) override {
    const cv::Mat img = checked(image);
    if (!(box.width >= 1 && box.height >= 1)) throw Error("face box must be at least 1x1 pixel");
    if (img.channels() == 1) return fit_in(dlib::cv_image<unsigned char>(img), to_dlib(box), 0);
    return fit_in(dlib::cv_image<dlib::bgr_pixel>(img), to_dlib(box), 0);
  }

 private:
  // Gray and BGR are wrapped without a copy; BGRA (e.g. PNG with alpha) is converted.
  static cv::Mat checked(const cv::Mat& image) {
    if (image.empty()) throw Error("cannot find faces in an empty image");
    if (image.depth() != CV_8U ||
        (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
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
    std::stable_sort(
        faces.begin(), faces.end(),
        [](const FaceLandmarks& a, const FaceLandmarks& b) { return a.box.area() > b.box.area(); });
    return faces;
  }

  template <typename Image>
  FaceLandmarks fit_in(const Image& img, const dlib::rectangle& rect, double score) const {
    FaceLandmarks f;
    f.box = to_cv(rect);
    f.detector_score = score;
    f.points = points_of(predictor_(img, rect));
    return f;
  }

  PackedShapePredictor predictor_;        // const use only: could be shared
  dlib::frontal_face_detector detector_;  // keeps scratch state: one thread at a time
};

}  // namespace

std::string default_landmark_model_path() {
  const char* env = std::getenv("HEADCAST_LANDMARK_MODEL");
  if (env != nullptr && *env != '\0') return env;
  return kSystemModel;
}

std::vector<Landmarks2d> fit_with_dlibs_own_predictor(const cv::Mat& image,
                                                      const std::vector<cv::Rect2f>& boxes,
                                                      const std::string& model_path) {
  if (image.empty() || image.type() != CV_8UC3) throw Error("the reference fit needs a BGR image");
  const std::string path = model_path.empty() ? default_landmark_model_path() : model_path;
  const dlib::shape_predictor sp = load_shape_predictor<dlib::shape_predictor>(path, "");
  std::vector<Landmarks2d> out;
  for (const cv::Rect2f& box : boxes)
    out.push_back(points_of(sp(dlib::cv_image<dlib::bgr_pixel>(image), to_dlib(box))));
  return out;
}

std::unique_ptr<LandmarkDetector> make_dlib_landmark_detector(const std::string& model_path) {
  if (!model_path.empty()) return std::make_unique<DlibLandmarkDetector>(model_path, "");
  return std::make_unique<DlibLandmarkDetector>(
      default_landmark_model_path(), " (install libdlib-data or set HEADCAST_LANDMARK_MODEL)");
}

}  // namespace headcast
