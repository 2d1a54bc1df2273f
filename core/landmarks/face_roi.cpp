#include "core/landmarks/face_roi.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace headcast {

cv::Matx23d FaceRoi::crop_to_image(int side) const {
  // Crop pixel (u, v) -> ROI-normalised (u/side - 0.5, v/side - 0.5) * size, rotated by
  // `rotation` (counter-clockwise in the image, whose y axis points down), plus the centre.
  const double s = double(size) / side;
  const double c = std::cos(rotation), sn = std::sin(rotation);
  // Rotation counter-clockwise on screen with y down: x' = c x + s y, y' = -s x + c y.
  const double a = s * c, b = s * sn, d = -s * sn, e = s * c;
  const double h = side / 2.0;
  return {a, b, centre.x - (a * h + b * h), d, e, centre.y - (d * h + e * h)};
}

cv::Matx23d FaceRoi::image_to_crop(int side) const {
  cv::Matx23d inv;
  cv::invertAffineTransform(crop_to_image(side), inv);
  return inv;
}

cv::Mat FaceRoi::crop(const cv::Mat& bgr, int side) const {
  cv::Mat out;
  cv::warpAffine(bgr, out, cv::Mat(image_to_crop(side)), cv::Size(side, side), cv::INTER_LINEAR,
                 cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

cv::Rect2f FaceRoi::bounds() const {
  const float h = size / 2 * (std::abs(std::cos(rotation)) + std::abs(std::sin(rotation)));
  return {centre.x - h, centre.y - h, 2 * h, 2 * h};
}

float roll_from_eyes(const cv::Point2f& right, const cv::Point2f& left) {
  // Image y points down: a face rolled counter-clockwise has its left eye (image right)
  // higher, i.e. a smaller y.
  return float(std::atan2(-(left.y - right.y), left.x - right.x));
}

}  // namespace headcast
