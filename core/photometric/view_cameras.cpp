#include "core/photometric/view_cameras.h"

#include "core/common/error.h"
#include "core/landmarks/dense_head_pose.h"
#include "core/landmarks/head_pose.h"
#include "core/landmarks/mesh_ict_correspondence.h"
#include "core/model/face_model.h"

namespace headcast {
namespace {

// Loaded on the first view that has dense points, then shared: it is read-only.
const MeshIctCorrespondence& dense_table() {
  static const MeshIctCorrespondence table = MeshIctCorrespondence::load();
  return table;
}

}  // namespace

TextureView texture_view(const FaceView& v, const std::vector<float>& vertices_cm,
                         const FaceModel& model, const HeadPose* guess) {
  // The 68 points at their vertices (as landmark_targets places a head).
  std::vector<Eigen::Vector3d> object(kNumLandmarks);
  for (int i = 0; i < kNumLandmarks; ++i) {
    const int q = model.landmark_vertices()[i];
    object[i] = {vertices_cm[3 * q], vertices_cm[3 * q + 1], vertices_cm[3 * q + 2]};
  }
  const std::vector<cv::Point2f> image(v.landmarks.points.begin(), v.landmarks.points.end());
  const HeadPose start = solve_head_pose(image, object, v.intrinsics, guess);
  TextureView out;
  out.image = v.image;
  out.landmarks = v.landmarks.points;
  out.camera.width = v.image.cols;
  out.camera.height = v.image.rows;
  out.camera.fx = v.intrinsics.fx;
  out.camera.fy = v.intrinsics.fy;
  out.camera.cx = v.intrinsics.cx;
  out.camera.cy = v.intrinsics.cy;
  out.camera.R = start.camera_from_model;
  out.camera.t = start.translation_cm;
  out.yaw_deg = start.yaw_deg;
  if (v.landmarks.mesh468.size() != 468) return out;
  // The dense points place the head on the photo better than the 68 (whose jaw follows
  // the outline of a turned head): held-out novel-view SSIM 0.539 -> 0.579 in-model,
  // 0.355 -> 0.431 on Surrey heads (docs/EVALUATION.md). The 68-point camera starts the solve.
  try {
    const HeadPose dense = estimate_head_pose_dense(
        v.landmarks.mesh468, dense_table().points(vertices_cm), v.intrinsics, &start);
    out.camera.R = dense.camera_from_model;
    out.camera.t = dense.translation_cm;
    out.yaw_deg = dense.yaw_deg;
  } catch (const Error&) {
    // No dense pose in front of the camera: the 68-point one stands.
  }
  return out;
}

}  // namespace headcast
