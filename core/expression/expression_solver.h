#pragma once
// Live expression: the 53 ICT expression weights (ARKit names, 0..1) of one tracked frame,
// solved from its 2D landmarks against the subject's identity shape and the tracked pose.
//
// The model: landmark point i of the face is X_i(w) = S_i + B_i w (cm, model frame), where S
// is the identity shape (no expression) and B_i the 3x53 expression deltas at that point
// (the ICT model is linear: the same deltas for every identity). Seen by the camera,
// x_i = project(R X_i(w) + t). The solver minimises
//
//   sum_i c_i |project(exp([dr]) R X_i(w) + t + dt) - x_i|^2 / s^2  +  prior * |w|^2
//
// over w in [0, 1]^53 and a pose correction (dr, dt), by a few Gauss-Newton passes. Each
// pass eliminates the 6 pose unknowns (Schur complement) and solves the 53-weight box-
// constrained quadratic by projected coordinate descent (exact for a convex box QP).
// s is the face's inter-ocular distance in pixels, so that `prior` does not depend on the
// image size: residuals are in eye distances. The pose is refined because the tracker's
// pose was fitted to a neutral face; an open jaw pulls it (pitch) otherwise.
//
// Points: the 68 iBUG landmarks at the ICT landmark vertices; where the landmarker gives the
// 468 dense mesh points (FaceLandmarks::mesh468), those too, at their fixed places on the ICT
// surface (core/landmarks/mesh_ict_correspondence.h), x and y only. Jaw-line points 1-17 of
// a turned head follow the visible outline rather than fixed vertices: beyond
// turned_yaw_deg those on the far side are left out.
//
// Pure: no threads, no state between frames; solve() is const and thread-safe.
#include <array>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/landmarks/head_pose.h"

namespace headcast {

class FaceModel;
class MeshIctCorrespondence;

struct ExpressionSolverParams {
  // Weight of |w|^2 against the residuals in eye distances squared. Small: a full blink
  // moves each eyelid point ~0.08 eye distances, so a blink of 1 costs ~0.026 and the prior
  // takes ~5 % of it; expressions the landmarks cannot see (gaze, cheek puff) stay at 0.
  double prior = 1e-3;
  // Times `prior` for the expressions the 68 points cannot tell apart from others: gaze
  // (eyeLook*: the iBUG points have no iris, and looking down lowers the lids like a
  // blink) and cheekPuff (no point on the cheeks). Without it a blink of 1 came out as
  // blink 0.77 + look down 0.24 on exact landmarks.
  double unobservable_prior_scale = 100;
  int gauss_newton_passes = 3;
  int coordinate_sweeps = 40;
  // Per-point weights, measured on the mouth-open clip (tests/core/expression/mouth_open_clip_test,
  // dlib on renders of a jaw opened to 1): with every point at 1 the held-open frames
  // solved as jawOpen ~0.45, because dlib's jaw outline (points 1-17) barely follows an
  // opening jaw and its inner lower lip (61-68) stops short of the real one. At 0.1 / 0.3 /
  // 0.3 they solve as 0.6-0.9, and the closed frames stay below 0.2. After the neutral
  // calibration (calibrate_neutral) they matter little: jaw 0.1-0.3, chin and inner lips
  // 0.3-1.0 moved the mean held-open jawOpen of eight identities by under 0.03.
  double jaw_weight = 0.1;        // points 1-6 and 12-17, the outline of the cheeks
  double chin_weight = 0.3;       // points 7-11, around the chin
  double inner_lip_weight = 0.3;  // points 61-68
  // Huber threshold in eye distances: a point further off counts linearly (its weight is
  // cut by huber / residual each pass), so one badly placed point cannot pull every weight.
  // 0: plain least squares.
  double huber = 0;
  double mesh_point_weight = 0.15;  // each of the 468 dense points, when present
  double turned_yaw_deg = 25;    // beyond: jaw points on the far side are left out
  bool refine_pose = true;
};

struct ExpressionResult {
  std::vector<float> weights;    // 53, FaceModel::expression_names() order, each in [0, 1]
  HeadPose pose;                 // the refined pose (camera_from_model, translation_cm)
  double rms_eye_distances = 0;  // residual RMS over the points used, in eye distances
};

class ExpressionSolver {
 public:
  // mesh: where the 468 dense points lie on the ICT model (null: the 68 only). Keeps a
  // pointer to neither: everything needed is copied.
  explicit ExpressionSolver(const FaceModel& model, const ExpressionSolverParams& params = {},
                            const MeshIctCorrespondence* mesh = nullptr);
  ~ExpressionSolver();
  ExpressionSolver(ExpressionSolver&&) noexcept;
  ExpressionSolver& operator=(ExpressionSolver&&) noexcept;

  // The subject's identity shape (V*3 floats, cm, no expression), e.g. the session's
  // latest mesh; until it is set, the model's neutral. Throws Error on a wrong size.
  void set_identity(const std::vector<float>& vertices_cm);

  // Weights of one frame: landmarks in pixels (corner origin), the tracker's pose and
  // intrinsics, mesh468 (may be empty). Throws Error for non-finite input or a pose that
  // puts the face behind the camera.
  ExpressionResult solve(const std::array<cv::Point2f, 68>& landmarks, const HeadPose& pose,
                         const PoseIntrinsics& intrinsics,
                         const std::vector<cv::Point3f>& mesh468 = {}) const;

  // Neutral calibration: moves the identity's points (in the image plane of this frame)
  // onto this frame's landmarks, after refining its pose with every weight at 0. For the
  // frame the subject's shape was made from (the frontal view, chosen with eyes open and
  // lips together). Why: the landmarker places its points with a bias of its own (dlib's
  // mouth corners and brows sit off the ICT landmark vertices by 1-3 px on a neutral face)
  // that no identity of the model reproduces; uncalibrated, the solve explains that bias
  // with expressions (a neutral face read as mouthLeft 0.6 + mouthRight 0.6, mouthFrown
  // 0.5, noseSneer 0.5) and those absorb part of every real movement. After it, the
  // neutral frame solves as no expression and the weights follow the change from it. Kept
  // until the next set_identity(). Throws Error as solve() does.
  void calibrate_neutral(const std::array<cv::Point2f, 68>& landmarks, const HeadPose& pose,
                         const PoseIntrinsics& intrinsics,
                         const std::vector<cv::Point3f>& mesh468 = {});

  int num_expressions() const;
  const ExpressionSolverParams& params() const;

 private:
  ExpressionResult solve_impl(const std::array<cv::Point2f, 68>& landmarks, const HeadPose& pose,
                              const PoseIntrinsics& intrinsics,
                              const std::vector<cv::Point3f>& mesh468, bool solve_weights) const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace headcast
