#include "core/shape/landmark_targets.h"

#include <cmath>

namespace headcast {

LandmarkTargets landmark_targets(const std::vector<float>& x, const std::array<int, 68>& lm,
                                 const Landmarks2d& pts, const PoseIntrinsics& k, int width,
                                 int height) {
  std::vector<Eigen::Vector3d> object(68);
  std::vector<cv::Point2f> image(pts.begin(), pts.end());
  for (int i = 0; i < 68; ++i) object[i] = {x[3 * lm[i]], x[3 * lm[i] + 1], x[3 * lm[i] + 2]};
  const HeadPose pose = solve_head_pose(image, object, k);
  const Eigen::Matrix3d& R = pose.camera_from_model;

  LandmarkTargets out;
  out.camera.width = width;
  out.camera.height = height;
  out.camera.fx = k.fx;
  out.camera.fy = k.fy;
  out.camera.cx = k.cx;
  out.camera.cy = k.cy;
  out.camera.R = R;
  out.camera.t = pose.translation_cm;
  out.rotation = pose.rotation();
  for (int i = 0; i < 68; ++i) {
    const Eigen::Vector3d& P = object[i];
    const Eigen::Vector3d c = out.camera.to_camera(P);
    // The point on pixel i's ray at the landmark vertex's depth, back in the model frame.
    const Eigen::Vector3d ray((image[i].x - k.cx) / k.fx, (image[i].y - k.cy) / k.fy, 1.0);
    const Eigen::Vector3d F = R.transpose() * (ray * c.z() - out.camera.t);
    out.points[i] = F.cast<float>();
  }
  out.rms_reprojection_px = pose.rms_reprojection_px;
  return out;
}

}  // namespace headcast
