#pragma once
// Rigid head pose from 2D landmarks with cv::solvePnP against the ICT model's landmark
// vertices (centimetres). Angles follow core/render/camera.h exactly:
//   R_head = frontal_camera_from_model()^T * camera_from_model, yaw/pitch/roll from it.
// Pixel coordinates are corner-origin (see landmark_detector.h).
#include <array>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/render/camera.h"

namespace headcast {

class FaceModel;

// Pinhole intrinsics without distortion.
struct PoseIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  // focal_px <= 0 picks the image width (about 53 deg horizontal field of view, typical
  // of webcams and phones); the principal point is the image centre.
  static PoseIntrinsics for_image(cv::Size image_size, double focal_px = 0);
};

struct HeadPose {
  double yaw_deg = 0, pitch_deg = 0, roll_deg = 0;  // camera.h conventions
  Eigen::Matrix3d camera_from_model = frontal_camera_from_model();
  Eigen::Vector3d translation_cm = Eigen::Vector3d::Zero();  // X_cam = R * X_model + t
  double rms_reprojection_px = 0;  // over the points used
  int num_points = 0;              // correspondences used

  HeadRotation rotation() const { return {yaw_deg, pitch_deg, roll_deg}; }
};

// Pose from explicit 2D-3D correspondences (at least 6, not all collinear). Without a
// guess, Levenberg-Marquardt starts from both EPnP and a frontal head and the better
// result wins; a guess near the answer (e.g. the previous video frame) is the only
// start, which halves the cost, unless it ends behind the camera. Throws Error if the
// sizes differ, there are too few points, or no pose puts the points in front of the
// camera.
HeadPose solve_head_pose(const std::vector<cv::Point2f>& image_points,
                         const std::vector<Eigen::Vector3d>& model_points,
                         const PoseIntrinsics& intrinsics, const HeadPose* initial_guess = nullptr);

// Where the 68 landmarks sit on a model shape: the standard vertices, and for the jaw
// points 1-8 and 10-17 the ICT substitutes further back on the jaw.
// With them, where the mesh landmarker's 468 points sit on it (mesh_ict_correspondence.h).
struct LandmarkModelPoints {
  std::array<Eigen::Vector3d, 68> points;
  std::array<Eigen::Vector3d, 68> jaw_substitutes;
  std::vector<Eigen::Vector3d> dense;  // 468 points; empty: no table
  // From `shape` (V*3 floats; empty: the model's neutral), the 468 points by
  // data/mediapipe/ict_correspondence.txt. Throws Error naming the table if it is missing
  // or malformed.
  static LandmarkModelPoints from_model(const FaceModel& model,
                                        const std::vector<float>& shape = {});
};

// What to do with the jaw contour (landmarks 1-17) of a turned head, where a 2D
// detector follows the visible outline rather than fixed points of the face.
// "Turned" is |yaw| > turned_yaw_deg as estimated from landmarks 18-68.
enum class JawHandling {
  kAllPoints,        // always use the 68 standard vertices
  kDropWhenTurned,   // turned: only landmarks 18-68
  kDropFarSide,      // turned: drop the jaw points on the side turned away
  kFarSubstitutes,   // turned: substitutes on the side turned away
  kNearSubstitutes,  // turned: substitutes on the side turned towards the camera
};
// Both measured on renders of the ICT head: see tests/core/landmarks/jaw_handling_test.cpp.
constexpr double kTurnedYawDeg = 30;
constexpr JawHandling kDefaultJawHandling = JawHandling::kDropFarSide;

// Pose from the 68 landmarks of one face. A first solve on landmarks 18-68 (brows, nose,
// eyes, mouth: fixed points of the face at any yaw) decides whether the head is turned.
HeadPose estimate_head_pose(const std::array<cv::Point2f, 68>& landmarks,
                            const LandmarkModelPoints& model, const PoseIntrinsics& intrinsics,
                            JawHandling jaw = kDefaultJawHandling,
                            double turned_yaw_deg = kTurnedYawDeg);

}  // namespace headcast
