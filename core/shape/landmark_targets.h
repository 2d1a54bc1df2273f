#pragma once
// Brings the 68 detected image points into the model's frame (METHOD.md, morphing: F_i).
// A 2D similarity cannot undo perspective (a frontal photo magnifies the nose relative
// to the jaw), so we go one step further than a similarity: the head pose is estimated
// by PnP against the blended model's landmark vertices, and each image point is
// back-projected along its camera ray to the depth of its landmark vertex. The result
// differs from the model's landmarks only across the viewing direction, by exactly what
// the image shows.
#include <Eigen/Core>
#include <array>

#include "core/landmarks/head_pose.h"
#include "core/render/camera.h"
#include "core/regions/face_regions.h"

namespace headcast {

struct LandmarkTargets {
  std::array<Eigen::Vector3f, 68> points;  // F_i, model frame, cm
  Camera camera;                            // the estimated camera (pose + intrinsics)
  HeadRotation rotation;                    // the head's rotation, camera.h conventions
  double rms_reprojection_px = 0;
};

LandmarkTargets landmark_targets(const std::vector<float>& model_vertices,
                                 const std::array<int, 68>& landmark_vertices,
                                 const Landmarks2d& image_points, const PoseIntrinsics& k,
                                 int image_width, int image_height);

}  // namespace headcast
