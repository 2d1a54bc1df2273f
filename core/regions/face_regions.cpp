#include "core/regions/face_regions.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/common/error.h"

namespace headcast {
namespace {

// 0-based landmark index ranges (inclusive) for each feature region's box.
std::vector<int> region_landmarks(Region r) {
  std::vector<int> idx;
  auto add = [&](int first, int last) {
    for (int i = first; i <= last; ++i) idx.push_back(i - 1);
  };
  switch (r) {
    case Region::kRest: add(1, 68); break;
    case Region::kNose: add(28, 36); break;
    case Region::kEyes: add(18, 27); add(37, 48); break;
    case Region::kMouth: add(49, 68); break;
  }
  return idx;
}

void normalise(cv::Mat& img, const cv::Mat& mask, const RegionImageParams& p) {
  cv::Scalar mean, stddev;
  cv::meanStdDev(img, mean, stddev, mask);
  const double gain = p.normalised_std / std::max(stddev[0], 1.0);
  img.convertTo(img, CV_32F, gain, p.normalised_mean - gain * mean[0]);
  cv::min(cv::max(img, 0.0), 255.0, img);
  if (!mask.empty()) img.setTo(0, mask == 0);
}

}  // namespace

CanonicalFace make_canonical_face(const Landmarks2d& ref, const RegionImageParams& p) {
  CanonicalFace c;
  c.size = p.canonical_size;
  cv::Rect2f box = cv::boundingRect(std::vector<cv::Point2f>(ref.begin(), ref.end()));
  const float scale = 0.8f * p.canonical_size / std::max(box.width, box.height);
  const cv::Point2f centre(box.x + box.width / 2, box.y + box.height / 2);
  for (int i = 0; i < 68; ++i)
    c.landmarks[i] = (ref[i] - centre) * scale + cv::Point2f(p.canonical_size / 2.f, p.canonical_size / 2.f);
  const float m = p.margin * p.canonical_size;
  for (int r = 0; r < kNumRegions; ++r) {
    std::vector<cv::Point2f> pts;
    for (int i : region_landmarks(static_cast<Region>(r))) pts.push_back(c.landmarks[i]);
    const cv::Rect2f b = cv::boundingRect(pts);
    c.rects[r] = cv::Rect2f(b.x - m, b.y - m, b.width + 2 * m, b.height + 2 * m);
  }
  return c;
}

cv::Matx23d similarity_transform(const Landmarks2d& from, const Landmarks2d& to) {
  constexpr int kFirst = 17;  // landmark 18
  const int n = 68 - kFirst;
  cv::Point2d mf(0, 0), mt(0, 0);
  for (int i = kFirst; i < 68; ++i) mf += cv::Point2d(from[i]), mt += cv::Point2d(to[i]);
  mf /= n;
  mt /= n;
  // Closed form for x' = s R x + t in 2D: a = s cos, b = s sin.
  double sxx = 0, a_num = 0, b_num = 0;
  for (int i = kFirst; i < 68; ++i) {
    const cv::Point2d f = cv::Point2d(from[i]) - mf, t = cv::Point2d(to[i]) - mt;
    sxx += f.dot(f);
    a_num += f.x * t.x + f.y * t.y;
    b_num += f.x * t.y - f.y * t.x;
  }
  if (sxx < 1e-9) throw Error("degenerate landmarks: all points coincide");
  const double a = a_num / sxx, b = b_num / sxx;
  return {a, -b, mt.x - (a * mf.x - b * mf.y), b, a, mt.y - (b * mf.x + a * mf.y)};
}

RegionImages extract_region_images(const cv::Mat& image, const Landmarks2d& landmarks,
                                   const CanonicalFace& canonical, const RegionImageParams& p) {
  if (image.empty()) throw Error("empty image");
  cv::Mat gray;
  if (image.channels() == 3) cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 4) cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  else gray = image;
  const cv::Matx23d T = similarity_transform(landmarks, canonical.landmarks);
  cv::Mat aligned;
  cv::warpAffine(gray, aligned, T, cv::Size(canonical.size, canonical.size), cv::INTER_LINEAR,
                 cv::BORDER_CONSTANT, cv::Scalar(0));
  RegionImages out;
  for (int i = 0; i < 68; ++i) {
    const cv::Point2f q = landmarks[i];
    out.canonical_landmarks[i] = cv::Point2f(static_cast<float>(T(0, 0) * q.x + T(0, 1) * q.y + T(0, 2)),
                                             static_cast<float>(T(1, 0) * q.x + T(1, 1) * q.y + T(1, 2)));
  }
  // Face mask for "rest": the hull of the jaw line and brows of this face itself, so the
  // outline (where the values are zero and non-zero) follows the person's face shape.
  cv::Mat face_mask(aligned.size(), CV_8U, cv::Scalar(0));
  std::vector<cv::Point> hull_in, hull;
  for (int i = 0; i < 27; ++i) hull_in.emplace_back(cv::Point(out.canonical_landmarks[i]));
  cv::convexHull(hull_in, hull);
  cv::fillConvexPoly(face_mask, hull, cv::Scalar(255));

  for (int r = 0; r < kNumRegions; ++r) {
    const cv::Rect2f& rect = canonical.rects[r];
    // Map the region rectangle onto the fixed output size (sub-pixel, via an affine crop).
    const cv::Size size = p.sizes[r];
    const cv::Matx23d crop(size.width / rect.width, 0, -rect.x * size.width / rect.width, 0,
                           size.height / rect.height, -rect.y * size.height / rect.height);
    cv::Mat region, mask;
    cv::warpAffine(aligned, region, crop, size, cv::INTER_AREA, cv::BORDER_CONSTANT, cv::Scalar(0));
    region.convertTo(region, CV_32F);
    if (static_cast<Region>(r) == Region::kRest)
      cv::warpAffine(face_mask, mask, crop, size, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
    normalise(region, mask, p);
    out.images[r] = region;
  }
  return out;
}

}  // namespace headcast
