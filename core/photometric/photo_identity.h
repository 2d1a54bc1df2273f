#pragma once
// Identity from photo-consistency (issue 10: "the depth that the +-30 degree views carry
// has to be used directly"). A surface point seen in two views shows the same local detail
// in both; where the shape's depth is wrong its two projections land on different skin,
// so the misregistration measures a shape error that the landmarks cannot see.
//
// Starting from a landmark fit (LandmarkFitResult: coefficients c_lm and the normal matrix
// `information` I of its last Gauss-Newton step, so that its cost near c_lm is
// (c - c_lm)^T I (c - c_lm) up to a constant), Gauss-Newton on the identity c and a small
// motion xi_k of every side view's camera (as view_alignment.h moves it) for
//
//   (c - c_lm)^T I (c - c_lm)
//     + weight * [ sum_k sum_i rho((s_k H_k(pi_k(X_i(c))) - H_0(pi_0(X_i(c)))) / sigma_k)
//                  + sum_k |w_k / w_sd|^2 + |d_k / d_sd|^2 ]
//
// over the face vertices X_i(c) = neutral_i + B_i c (the fitter's face basis) that the
// reference view (the smallest |yaw|) and side view k both see well on the start's shape
// (decided once: the steps move the face by a millimetre or two), that neither view's
// solved expression moves (expression_moved_cm), within the inner face
// (the hull of landmarks 18-68, grown by inner_margin_iod): the outer cheeks and jaw
// border on hair, ears and background in real photos, and on the test heads outside the
// model their detail pulled the fit the wrong way (docs/EVALUATION.md). H is the
// band-passed grey image (image_band.h), s_k matches the views' contrast, sigma_k is the
// residuals' robust spread at the start, rho Huber's. weight < 1 because neighbouring
// vertices' residuals are not independent (they sample overlapping blur); it and the
// other settings were chosen on the tuning heads (docs/EVALUATION.md).
#include <Eigen/Core>
#include <vector>

#include "core/fitting/landmark_fit.h"
#include "core/texture/texture_types.h"

namespace headcast {

class FaceModel;
class ViewSamplingCache;

struct PhotoIdentityParams {
  double weight = 0.05;
  int iterations = 3;
  double detail_sigma_px = 1.0, shading_sigma_px = 6.0;  // the band (image_band.h)
  float min_cos = 0.35f;   // both views see the point at most ~70 degrees off
  double huber_k = 1.345;  // in units of sigma_k
  double inner_margin_iod =
      0.25;             // the inner face's hull grown by this fraction of the eye distance
  int vertex_step = 1;  // every n-th face vertex
  double rotation_sd_deg = 2.0, translation_sd_cm = 0.5;  // the side cameras' prior
  int min_points = 200;  // shared points a side view needs to count
  // A vertex that a view's solved expression (LandmarkFitResult::expressions) moves by more
  // than this is left out of that view's pairs: where a smile or an open mouth moved the
  // surface, the shared neutral head cannot match the view's detail. 0.45 cm was chosen on
  // the tuning heads seen smiling (method_eval --smile; docs/EVALUATION.md); <= 0: every
  // vertex is used.
  double expression_moved_cm = 0.45;
};

struct PhotoIdentityResult {
  Eigen::VectorXd coeffs;
  std::vector<TextureView> views;  // the input views with the side cameras refined
  int points = 0;                  // shared points of the last step, all side views
  double sigma_start = 0;          // the side views' mean sigma_k at the start (grey levels)
};

// start_shape: fitter.shape(start.coeffs), which the caller has already made to place the
// views (a head's shape is ~3 ms). views: the views with cameras that place it on them
// (texture_view, best aligned: align_view_cameras). cache: the one the alignment filled, so
// that the bands and the reference's support it made are not made again. Returns the start's
// coefficients unchanged when no side view shares enough points with the reference. Throws Error if
// start has no information matrix of the fitter's size, start_shape is not of the model's
// size or the views have no camera of their image's size.
PhotoIdentityResult refine_identity_photometric(
    const FaceModel& model, const LandmarkFitter& fitter, const LandmarkFitResult& start,
    const std::vector<float>& start_shape, const std::vector<TextureView>& views,
    const PhotoIdentityParams& params = {}, ViewSamplingCache* cache = nullptr);

}  // namespace headcast
