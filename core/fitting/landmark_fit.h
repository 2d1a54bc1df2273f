#pragma once
// A landmark-only morphable-model fit (the approach of libraries such as eos): the ICT
// identity coefficients c and one head pose per view that best explain the 68 image
// points of one or more views, with a Gaussian prior on c:
//
//   min_c  sum_views sum_i |proj_v(L_i(c)) - p_vi|^2 / sigma_px^2  +  |c - c0|^2 / prior_sd^2
//
// where L_i(c) = neutral_i + sum_k c_k identity_k,i is landmark vertex i. Gauss-Newton on
// c, alternating with a PnP re-estimate of each view's pose. Several views (frontal and
// about ±30 degrees yaw) constrain depth that one frontal view cannot; in the turned ones
// the jaw points of the cheek turned away follow the model's occluding contour
// (jaw_contour.h) instead of fixed vertices.
//
// With expression_prior_sd > 0 each view v also has its own ICT expression weights w_v
// (in [0, 1]): L_vi = neutral_i + identity(c)_i + expression(w_v)_i, with a Gaussian
// prior |w_v|^2 / expression_prior_sd^2, so that a smile or an open mouth in one view is
// explained as an expression of that view, not as the head's shape. After the identity
// alone, each iteration solves the weights of every view for the current identity (a
// box-constrained quadratic, by projected coordinate descent), then the identity for
// those weights. The result's shape is the identity alone: neutral.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/fitting/jaw_contour.h"
#include "core/landmarks/face_view.h"
#include "core/landmarks/head_pose.h"
#include "core/landmarks/mesh_ict_correspondence.h"
#include "core/model/landmarks2d.h"

namespace headcast {

class FaceModel;

struct LandmarkFitParams {
  int modes = 100;        // identity modes fitted (of the model's 100)
  double sigma_px = 2.0;  // expected landmark noise, pixels
  // > 0: the noise in proportion to the face instead: sigma_iod times the view's outer
  // inter-ocular distance (landmarks 37-46), so that it holds at any face size.
  double sigma_iod = 0;
  double prior_sd = 1.0;  // prior standard deviation of each coefficient around c0
  int iterations = 6;     // pose / shape alternations
  // Per-landmark noise: landmark i's standard deviation is sigma_px * point_scale[i]
  // (all 1: every point is as reliable as any other).
  std::array<double, 68> point_scale = uniform_point_scale();
  // > 0: robust (Huber) weights, re-estimated every iteration: a point whose residual
  // exceeds huber_k standard deviations counts as if it were only that far off.
  double huber_k = 0;
  // > 0: in views that carry the mesh landmarker's 468 points (FaceLandmarks::mesh468) and
  // with a correspondence table set (LandmarkFitter::use_dense_points), those points
  // replace the 68, each with noise dense_sigma_iod times the view's outer inter-ocular
  // distance. The face-oval points count only within 15 degrees of frontal, as the jaw.
  // Views without them keep the 68 points and the settings above.
  double dense_sigma_iod = 0;
  // > 0: solve each view's expression weights with the identity (see the top), with this
  // prior standard deviation per weight. Seven are solved (jawOpen, mouthSmile_L/R,
  // eyeBlink_L/R, mouthPucker, mouthFunnel: landmark_fit.cpp says why); the others stay 0.
  // Costs p.iterations + 3 more iterations.
  double expression_prior_sd = 0;
  // A view whose weights, solved for the identity of the plain fit, all stay below this
  // keeps no expression in the joint fit: small expressions are explained as well by the
  // identity, and only a clear one (a smile, an open mouth) is worth the freedom.
  double expression_gate = 0;
  // What the jaw contour (landmarks 1-17) counts for in a view turned 15 degrees or more
  // from frontal, where a detector follows the visible outline, not fixed vertices:
  //   kDrop:    not at all (only near frontal, at the fixed vertices);
  //   kContour: the points of the side turned away (1-6 or 12-17) are contour
  //             correspondences. Each is matched, every iteration, to the vertex of its
  //             horizontal line across the cheek that lies outermost in the image at the
  //             view's pose and current shape: the occluding contour ("landmark marching",
  //             Zhu et al., CVPR 2015). The chin (7-11) and the side turned towards the
  //             camera keep their fixed vertices (core/fitting/jaw_contour.h).
  // Views whose FaceLandmarks::jaw_follows_outline is false (fixed places, not an outline)
  // drop the turned jaw either way. The pose itself is solved from the 68 fixed vertices
  // (landmark_fit.cpp says why).
  enum class TurnedJaw { kDrop, kContour };
  TurnedJaw turned_jaw = TurnedJaw::kDrop;
  // A contour correspondence's noise, as a multiple of the jaw point's (robust-fit: 1, the
  // same; ShapeMethodParams says what else was tried).
  double contour_scale = 1.0;

  static std::array<double, 68> uniform_point_scale() {
    std::array<double, 68> s;
    s.fill(1.0);
    return s;
  }
};

// The relative reliability of dlib's 68-point predictor per facial part, measured against
// the exact landmark projections of rendered test heads (tools/method_eval
// --landmark-stats, tuning subjects, docs/EVALUATION.md): mean error jaw 1.3x, brows
// 2.0x, nose 1.25x, mouth 1.4x that of the eye corners and lids.
std::array<double, 68> dlib_point_scale();

struct LandmarkFitResult {
  Eigen::VectorXd coeffs;       // c, standard deviations
  std::vector<HeadPose> poses;  // one per view
  double rms_px = 0;            // landmark residual over all views
  // With expression_prior_sd > 0: each view's expression weights (53, FaceModel's order);
  // else empty.
  std::vector<std::vector<float>> expressions;
  // The last identity step's Gauss-Newton normal matrix (modes x modes: the data term's
  // J^T W J plus the prior's): the fit's cost near coeffs is (c - coeffs)^T information
  // (c - coeffs) plus a constant, which lets another term join it (photo_identity.h).
  Eigen::MatrixXd information;
};

class LandmarkFitter {
 public:
  explicit LandmarkFitter(const FaceModel& model, int modes = 100);

  // c0: prior mean (empty = zeros, the mean face).
  LandmarkFitResult fit(const std::vector<FaceView>& views, const LandmarkFitParams& params,
                        const Eigen::VectorXd& c0 = {}) const;

  // Least-squares identity coefficients of a shape over the face vertices (the ICT narrow
  // face area), with a small ridge: how the identity basis sees a given head.
  Eigen::VectorXd project_shape(const std::vector<float>& vertices) const;

  // The contour candidates of jaw landmark i (0-based): model vertex indices, the
  // landmark's own first; empty for the chin (6-10). For tests and tools.
  std::vector<int> jaw_contour_candidates(int i) const;

  // Lets fits with dense_sigma_iod > 0 use the 468 mesh points, placed on the shape by
  // this table (mesh_ict_correspondence.h).
  void use_dense_points(const MeshIctCorrespondence& table);
  bool has_dense_points() const { return dense_basis_.size() > 0; }
  const FaceModel& model() const { return model_; }
  // The identity basis at the face vertices (the ICT narrow face area, project_shape's):
  // rows 3i..3i+2 are face_vertices()[i]'s x, y, z, one column per mode (cm per sd).
  const Eigen::MatrixXf& face_basis() const { return face_basis_; }
  const std::vector<int>& face_vertices() const { return face_vertices_; }

  // neutral + sum_k c_k identity_k (V*3 floats, cm).
  std::vector<float> shape(const Eigen::VectorXd& coeffs) const;
  // vertices + sum_k dc_k identity_k.
  std::vector<float> add_identity(std::vector<float> vertices, const Eigen::VectorXd& dc) const;

 private:
  const FaceModel& model_;
  int modes_;
  Eigen::MatrixXd landmark_basis_;       // (68*3) x modes
  Eigen::VectorXd landmark_neutral_;     // 68*3
  Eigen::MatrixXd dense_basis_;          // (468*3) x modes: the table's points; empty: not set
  Eigen::VectorXd dense_neutral_;        // 468*3
  Eigen::MatrixXd landmark_expression_;  // (68*3) x fitted: expression deltas at the landmarks
  Eigen::MatrixXd dense_expression_;     // (468*3) x fitted, at the table's points; empty: not set
  std::vector<int> fitted_expressions_;  // the model's indices of the fitted expressions
  Eigen::MatrixXf face_basis_;           // (face vertices*3) x modes, for project_shape
  Eigen::LDLT<Eigen::MatrixXd> face_normal_;  // (B^T B + ridge) of face_basis_
  std::vector<int> face_vertices_;
  JawContour jaw_contour_;  // the turned views' jaw (TurnedJaw::kContour)
};

// The product's fitter: every identity mode, and the 468-point table from data/
// (MeshIctCorrespondence::load()) for dense-fit. Throws Error naming the table if it is
// missing or malformed.
LandmarkFitter make_landmark_fitter(const FaceModel& model);

}  // namespace headcast
