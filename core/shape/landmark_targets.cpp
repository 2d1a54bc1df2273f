#include "core/shape/landmark_targets.h"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace headcast {

PinholeIntrinsics PinholeIntrinsics::guess(int width, int height) {
  return {static_cast<double>(width), static_cast<double>(width), width / 2.0, height / 2.0};
}

LandmarkTargets landmark_targets(const std::vector<float>& x, const std::array<int, 68>& lm,
                                 const Landmarks2d& pts, const PinholeIntrinsics& k, int width,
                                 int height) {
  std::vector<cv::Point3d> object(68);
  std::vector<cv::Point2d> image(68);
  for (int i = 0; i < 68; ++i) {
    object[i] = {x[3 * lm[i]], x[3 * lm[i] + 1], x[3 * lm[i] + 2]};
    image[i] = {pts[i].x, pts[i].y};
  }
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  // Start from a frontal head at the distance its apparent size implies.
  const double eye_px = cv::norm(image[36] - image[45]);
  const double eye_cm = cv::norm(object[36] - object[45]);
  const double z0 = eye_px > 1 ? k.fx * eye_cm / eye_px : 60.0;
  cv::Mat R0;
  cv::eigen2cv(Eigen::Matrix3d(frontal_camera_from_model()), R0);
  cv::Mat rvec, tvec = (cv::Mat_<double>(3, 1) << 0, 0, z0);
  cv::Rodrigues(R0, rvec);
  cv::solvePnP(object, image, K, cv::noArray(), rvec, tvec, true, cv::SOLVEPNP_ITERATIVE);

  LandmarkTargets out;
  cv::Mat Rm;
  cv::Rodrigues(rvec, Rm);
  Eigen::Matrix3d R;
  cv::cv2eigen(Rm, R);
  out.camera.width = width;
  out.camera.height = height;
  out.camera.fx = k.fx;
  out.camera.fy = k.fy;
  out.camera.cx = k.cx;
  out.camera.cy = k.cy;
  out.camera.R = R;
  out.camera.t = Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  out.rotation = head_rotation_from_matrix(frontal_camera_from_model().transpose() * R);
  double sq = 0;
  for (int i = 0; i < 68; ++i) {
    const Eigen::Vector3d P(object[i].x, object[i].y, object[i].z);
    const Eigen::Vector3d c = out.camera.to_camera(P);
    // The point on pixel i's ray at the landmark vertex's depth, back in the model frame.
    const Eigen::Vector3d ray((image[i].x - k.cx) / k.fx, (image[i].y - k.cy) / k.fy, 1.0);
    const Eigen::Vector3d F = R.transpose() * (ray * c.z() - out.camera.t);
    out.points[i] = F.cast<float>();
    sq += (out.camera.project(P) - Eigen::Vector2d(image[i].x, image[i].y)).squaredNorm();
  }
  out.rms_reprojection_px = std::sqrt(sq / 68);
  return out;
}

}  // namespace headcast
