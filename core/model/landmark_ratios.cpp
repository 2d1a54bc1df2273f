#include "core/model/landmark_ratios.h"

namespace headcast {

double eye_aspect_ratio(const Landmarks2d& p) {
  // 0-based: the right eye is 36-41, the left 42-47; corners at +0 and +3, upper lid at
  // +1, +2, lower lid at +5, +4.
  auto ear = [&](int o) {
    const double width = cv::norm(p[o] - p[o + 3]);
    if (width < 1e-3) return 0.0;
    return (cv::norm(p[o + 1] - p[o + 5]) + cv::norm(p[o + 2] - p[o + 4])) / (2 * width);
  };
  return 0.5 * (ear(36) + ear(42));
}

double mouth_aspect_ratio(const Landmarks2d& p) {
  // 0-based: inner lip corners 60 and 64; upper inner lip 61-63 over lower 67-65.
  const double width = cv::norm(p[60] - p[64]);
  if (width < 1e-3) return 0.0;
  return (cv::norm(p[61] - p[67]) + cv::norm(p[62] - p[66]) + cv::norm(p[63] - p[65])) /
         (3 * width);
}

}  // namespace headcast
