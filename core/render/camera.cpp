#include "core/render/camera.h"

#include <Eigen/Geometry>

#include <cmath>

namespace headcast {
namespace {
constexpr double kDegToRad = M_PI / 180.0;
}

Eigen::Matrix3d head_rotation_matrix(const HeadRotation& r) {
  using Eigen::AngleAxisd;
  using Eigen::Vector3d;
  return (AngleAxisd(r.yaw_deg * kDegToRad, Vector3d::UnitY()) *
          AngleAxisd(-r.pitch_deg * kDegToRad, Vector3d::UnitX()) *
          AngleAxisd(r.roll_deg * kDegToRad, Vector3d::UnitZ()))
      .toRotationMatrix();
}

HeadRotation head_rotation_from_matrix(const Eigen::Matrix3d& m) {
  // m = Ry(a) Rx(b) Rz(c):  m(1,2) = -sin b, m(0,2) = sin a cos b, m(2,2) = cos a cos b,
  //                         m(1,0) = cos b sin c, m(1,1) = cos b cos c.
  const double b = std::asin(std::max(-1.0, std::min(1.0, -m(1, 2))));
  const double a = std::atan2(m(0, 2), m(2, 2));
  const double c = std::atan2(m(1, 0), m(1, 1));
  return {a / kDegToRad, -b / kDegToRad, c / kDegToRad};
}

Eigen::Matrix3d frontal_camera_from_model() { return Eigen::Vector3d(1, -1, -1).asDiagonal(); }

Camera Camera::moved(const Eigen::Vector3d& w, const Eigen::Vector3d& d) const {
  const double angle = w.norm();
  const Eigen::Matrix3d dR = angle > 0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                                       : Eigen::Matrix3d::Identity();
  Camera out = *this;
  out.R = dR * R;
  out.t = dR * t + d;
  return out;
}

Camera Camera::looking_at_head(int width, int height, double horizontal_fov_deg, double distance_cm,
                               const Eigen::Vector3d& target, const HeadRotation& rotation) {
  Camera cam;
  cam.width = width;
  cam.height = height;
  cam.fx = cam.fy = 0.5 * width / std::tan(0.5 * horizontal_fov_deg * kDegToRad);
  cam.cx = 0.5 * width;
  cam.cy = 0.5 * height;
  cam.R = frontal_camera_from_model() * head_rotation_matrix(rotation);
  // The target sits on the optical axis at `distance_cm`.
  cam.t = Eigen::Vector3d(0, 0, distance_cm) - cam.R * target;
  return cam;
}

}  // namespace headcast
