#pragma once
// Head pose from the mesh landmarker's 468 points against the subject's current shape:
// perspective PnP (solve_head_pose, head_pose.h) of the points' image positions (all but
// the 36 face-oval points) against their places on the ICT shape
// (mesh_ict_correspondence.h). The focal length is the
// intrinsics' (configured: PoseIntrinsics::for_image picks the image width unless one is
// given); it is not estimated here.
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/landmarks/head_pose.h"
#include "core/landmarks/landmark_detector.h"

namespace headcast {

// Whether point i (of 468) is on MediaPipe's face oval (FACEMESH_FACE_OVAL): an outline
// point that, like iBUG's jaw, follows the visible border of a turned head.
bool is_face_oval_point(int i);

// mesh468: the landmarker's points (x, y used); shape_points: mesh_ict_correspondence's
// points on the current shape. Throws Error if either is not 468 points or no pose fits.
HeadPose estimate_head_pose_dense(const std::vector<cv::Point3f>& mesh468,
                                  const std::vector<Eigen::Vector3d>& shape_points,
                                  const PoseIntrinsics& intrinsics,
                                  const HeadPose* initial_guess = nullptr);

// The pose of one detected face: from its 468 points against model.dense where it has them
// (the mesh landmarker; docs/EVALUATION.md: pitch MAE 0.8 against 4.1 degrees for dlib's 68
// on the head-turn renders), else from its 68 points (estimate_head_pose with `jaw`).
// initial_guess: as solve_head_pose's (the previous frame's pose while tracking). Throws
// Error if no pose fits.
HeadPose estimate_face_pose(const FaceLandmarks& face, const LandmarkModelPoints& model,
                            const PoseIntrinsics& intrinsics, JawHandling jaw = kDefaultJawHandling,
                            const HeadPose* initial_guess = nullptr);

}  // namespace headcast
