#include "core/tracking/face_box.h"

#include <algorithm>
#include <cmath>

namespace headcast {

FaceBoxModel::FaceBoxModel(const LandmarkModelPoints& model, const FaceBoxParams& params)
    : centroid_(Eigen::Vector3d::Zero()), defaults_(params), current_(params) {
  for (const Eigen::Vector3d& p : model.points) centroid_ += p;
  centroid_ /= 68;
}

double FaceBoxModel::pixels_per_cm(const HeadPose& pose, double fx) const {
  const double z = (pose.camera_from_model * centroid_ + pose.translation_cm).z();
  return z > 0 ? fx / z : 0;
}

cv::Rect2f FaceBoxModel::box(const std::array<cv::Point2f, 68>& points, const HeadPose* pose,
                             double fx) const {
  const double w = pose != nullptr ? current_.scale_cm * pixels_per_cm(*pose, fx) : 0;
  // No usable pose: the points' extent, which is right for a frontal face.
  if (!(w > 0)) return detector_box_from_extent(points, current_.offset_x, current_.offset_y);
  const cv::Point2f m = landmark_mean(points);
  const double cx = m.x + current_.offset_x * w, cy = m.y + current_.offset_y * w;
  return cv::Rect2f(float(cx - w / 2), float(cy - w / 2), float(w), float(w));
}

void FaceBoxModel::calibrate(const cv::Rect2f& det, const std::array<cv::Point2f, 68>& points,
                             const HeadPose& pose, double fx) {
  const double ppcm = pixels_per_cm(pose, fx);
  const double w = det.width;
  if (!(ppcm > 0) || !(w > 0)) return;
  const cv::Point2f m = landmark_mean(points);
  // Clamped to about three standard deviations (as measured on the example photos) around
  // the defaults: one odd detection (a box from another pyramid level, a half-occluded
  // face) must not throw the model off.
  auto clamp_near = [](double v, double centre, double spread) {
    return std::clamp(v, centre - spread, centre + spread);
  };
  const double scale = clamp_near(w / ppcm, defaults_.scale_cm, 0.25 * defaults_.scale_cm);
  const double ox = clamp_near((det.x + det.width / 2 - m.x) / w, defaults_.offset_x, 0.1);
  const double oy = clamp_near((det.y + det.height / 2 - m.y) / w, defaults_.offset_y, 0.1);
  const double a = current_.learning_rate;
  current_.scale_cm += a * (scale - current_.scale_cm);
  current_.offset_x += a * (ox - current_.offset_x);
  current_.offset_y += a * (oy - current_.offset_y);
}

void FaceBoxModel::reset() { current_ = defaults_; }

}  // namespace headcast
