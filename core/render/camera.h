#pragma once
// Pinhole camera and head-rotation conventions shared by the renderer, pose estimation
// and the synthetic test subjects.
//
// Camera frame (OpenCV): x right, y down, z forward into the scene; pixel = K * X / z.
// Model frame (ICT): x subject's left, y up, z out of the face; centimetres.
// A head looking straight at the camera has camera_from_model = diag(1, -1, -1):
// the subject's left (+x) appears on the image's right.
//
// Head rotation (degrees), applied in the model frame: R_head = Ry(yaw) * Rx(-pitch) * Rz(roll)
//   yaw   > 0: the head turns towards the subject's left; the nose moves to image right,
//               and the camera sees more of the subject's right cheek.
//   pitch > 0: the head tilts up (nose up, chin forward).
//   roll  > 0: the head tilts so that the subject's left side rises: as seen by the
//               viewer the face turns counter-clockwise in the image.
// camera_from_model = diag(1,-1,-1) * R_head, and X_cam = camera_from_model * X + t.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace headcast {

struct HeadRotation {
  double yaw_deg = 0, pitch_deg = 0, roll_deg = 0;
};

// R_head = Ry(yaw) * Rx(-pitch) * Rz(roll), in the model frame.
Eigen::Matrix3d head_rotation_matrix(const HeadRotation& r);
// Inverse of head_rotation_matrix for |pitch| < 90 degrees.
HeadRotation head_rotation_from_matrix(const Eigen::Matrix3d& r_head);
// diag(1,-1,-1): model axes seen by a camera the face looks straight into.
Eigen::Matrix3d frontal_camera_from_model();

struct Camera {
  int width = 640, height = 480;
  double fx = 600, fy = 600, cx = 320, cy = 240;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // camera_from_model rotation
  Eigen::Vector3d t = Eigen::Vector3d::Zero();      // camera_from_model translation (cm)

  Eigen::Vector3d to_camera(const Eigen::Vector3d& model_point) const {
    return R * model_point + t;
  }
  // Pixel of a model point (x right, y down, origin at the top-left pixel's corner).
  Eigen::Vector2d project(const Eigen::Vector3d& model_point) const {
    return pixel_of(to_camera(model_point));
  }
  // The same for a point already in the camera's frame (to_camera's result).
  Eigen::Vector2d pixel_of(const Eigen::Vector3d& c) const {
    return {fx * c.x() / c.z() + cx, fy * c.y() / c.z() + cy};
  }

  // d pixel / d camera-frame point at camera-frame point p (project's derivative there).
  Eigen::Matrix<double, 2, 3> projection_jacobian(const Eigen::Vector3d& p) const {
    const double iz = 1.0 / p.z();
    Eigen::Matrix<double, 2, 3> J;
    J << fx * iz, 0, -fx * p.x() * iz * iz, 0, fy * iz, -fy * p.y() * iz * iz;
    return J;
  }

  // The camera after a small motion in its own frame, X_c -> exp([w]x) X_c + d (w: axis
  // times angle, radians; d: cm): the step of the photometric fits (view_alignment.h,
  // photo_identity.h).
  Camera moved(const Eigen::Vector3d& w, const Eigen::Vector3d& d) const;

  // A camera `distance_cm` in front of `target` (model frame), looking at it, with the
  // head rotated by `rotation` about `target`, and a horizontal field of view in degrees.
  static Camera looking_at_head(int width, int height, double horizontal_fov_deg,
                                double distance_cm, const Eigen::Vector3d& target,
                                const HeadRotation& rotation = {});
};

}  // namespace headcast
