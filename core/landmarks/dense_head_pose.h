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

namespace headcast {

// mesh468: the landmarker's points (x, y used); shape_points: mesh_ict_correspondence's
// points on the current shape. Throws Error if either is not 468 points or no pose fits.
HeadPose estimate_head_pose_dense(const std::vector<cv::Point3f>& mesh468,
                                  const std::vector<Eigen::Vector3d>& shape_points,
                                  const PoseIntrinsics& intrinsics,
                                  const HeadPose* initial_guess = nullptr);

}  // namespace headcast
