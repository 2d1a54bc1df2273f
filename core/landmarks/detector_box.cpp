#include "core/landmarks/detector_box.h"

#include <algorithm>

namespace headcast {

cv::Point2f landmark_mean(const Landmarks2d& points) {
  cv::Point2f m(0, 0);
  for (const cv::Point2f& p : points) m += p;
  return m * (1.f / 68);
}

double iou(const cv::Rect2f& a, const cv::Rect2f& b) {
  const double inter = (a & b).area();
  const double uni = double(a.area()) + b.area() - inter;
  return uni > 0 ? inter / uni : 0;
}

cv::Rect2f detector_box_from_extent(const Landmarks2d& points, double offset_x, double offset_y) {
  float y0 = points[0].y, y1 = y0;
  for (const cv::Point2f& p : points) y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  const double w = 1.09 * (y1 - y0);
  const cv::Point2f m = landmark_mean(points);
  const double cx = m.x + offset_x * w, cy = m.y + offset_y * w;
  return cv::Rect2f(float(cx - w / 2), float(cy - w / 2), float(w), float(w));
}

}  // namespace headcast
