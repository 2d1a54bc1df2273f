#include "core/landmarks/dense_head_pose.h"

#include <algorithm>
#include <array>

#include "core/common/error.h"

namespace headcast {
namespace {

// MediaPipe's face oval (its FACEMESH_FACE_OVAL chain). Left out of the pose: like iBUG's
// jaw on a turned head, these border points follow the visible outline more than fixed
// points of the face, and they are where the ICT table's snap is least certain. On the
// head-turn renders leaving them out changed the pitch MAE from 3.10 to 2.89 degrees and
// the yaw MAE from 0.99 to 0.92 (tests/core/landmarks/mesh_ict_test.cpp).
constexpr std::array<int, 36> kFaceOval = {
    10,  338, 297, 332, 284, 251, 389, 356, 454, 323, 361, 288, 397, 365, 379, 378, 400, 377,
    152, 148, 176, 149, 150, 136, 172, 58,  132, 93,  234, 127, 162, 21,  54,  103, 67,  109};

}  // namespace

bool is_face_oval_point(int i) {
  return std::find(kFaceOval.begin(), kFaceOval.end(), i) != kFaceOval.end();
}

HeadPose estimate_head_pose_dense(const std::vector<cv::Point3f>& mesh468,
                                  const std::vector<Eigen::Vector3d>& shape_points,
                                  const PoseIntrinsics& intrinsics, const HeadPose* initial_guess) {
  if (mesh468.size() != 468 || shape_points.size() != 468)
    throw Error("dense head pose needs 468 image points and 468 shape points");
  std::vector<cv::Point2f> image;
  std::vector<Eigen::Vector3d> model;
  image.reserve(468);
  model.reserve(468);
  for (int i = 0; i < 468; ++i) {
    if (is_face_oval_point(i)) continue;
    image.emplace_back(mesh468[i].x, mesh468[i].y);
    model.push_back(shape_points[i]);
  }
  return solve_head_pose(image, model, intrinsics, initial_guess);
}

HeadPose estimate_face_pose(const FaceLandmarks& face, const LandmarkModelPoints& model,
                            const PoseIntrinsics& intrinsics, JawHandling jaw,
                            const HeadPose* initial_guess) {
  if (face.mesh468.size() == 468 && model.dense.size() == 468)
    return estimate_head_pose_dense(face.mesh468, model.dense, intrinsics, initial_guess);
  return estimate_head_pose(face.points, model, intrinsics, jaw);
}

}  // namespace headcast
