#include "core/shape/shape_methods.h"

#include <chrono>

#include "core/common/error.h"
#include "core/database/head_database.h"
#include "core/model/face_model.h"
#include "core/photometric/view_cameras.h"
#include "core/texture/image_band.h"
#include "core/texture/view_alignment.h"

namespace headcast {
// The noise the evaluation measured: dlib's mean landmark error is ~6 % of the outer
// inter-ocular distance on the test heads (docs/EVALUATION.md), the same for every point.
LandmarkFitParams ShapeMethodParams::uniform_fit_params() {
  LandmarkFitParams p;
  p.sigma_iod = 0.06;
  return p;
}

// Per-part noise (dlib_point_scale) with the overall level chosen on tuning subjects
// (tools/method_eval --in-model-seed 555 --out-of-model-seed 3030: 0.08, 0.10, 0.12, 0.15,
// 0.2 tried; 0.10 best over both sets): dlib's errors are correlated along each contour,
// so they constrain the shape less than independent noise of the same size would. Huber
// weights (huber_k 1 and 1.5) changed nothing measurable, so they are off.
// Each view's expression is solved with the identity where the view shows one clearly
// (LandmarkFitParams::expression_prior_sd, expression_gate; tests/core/shape/
// expression_leak_test.cpp): prior sd 1 and gate 0.3 chosen on the tuning subjects (sd 1
// and 4, gate 0, 0.3 and 0.5 tried; hybrid robust-fit -3.3 / -11.1 % against the mean head
// without, -4.0 / -11.6 % with) and the leak test (0.27 mm; 1.33 mm without).
// In turned views the jaw points of the side turned away are contour correspondences
// (LandmarkFitParams::TurnedJaw::kContour): on the tuning subjects (hybrid) -4.0 / -11.6 %
// against the mean head without, -3.0 / -15.9 % with; the contour's noise as the jaw's
// (0.8x, 1.25x, 1.6x, 2.5x tried: within 1.5 % on Surrey heads, worse beyond 1.25x). Both
// other variants (the chin and the near side dropped too, or only the near side) and a pose
// solved on the matched contour were worse (docs/EVALUATION.md).
LandmarkFitParams ShapeMethodParams::robust_fit_params() {
  LandmarkFitParams p;
  p.turned_jaw = LandmarkFitParams::TurnedJaw::kContour;
  p.point_scale = dlib_point_scale();
  p.sigma_iod = 0.10;
  p.expression_prior_sd = 1.0;
  p.expression_gate = 0.3;
  return p;
}

// robust-fit, with the 468 points' noise level chosen on the tuning subjects
// (tools/method_eval --landmarker mesh --in-model-seed 555 --out-of-model-seed 3030
// --dense-sigma-iod S: 0.10, 0.15, 0.2, 0.3, 0.5 tried; 0.2 best over both sets, 0.15-0.3
// within 1 %). The network's points are correlated (it places a whole face at once), so
// each counts for much less than an independent measurement of that noise would.
LandmarkFitParams ShapeMethodParams::dense_fit_params() {
  LandmarkFitParams p = robust_fit_params();
  p.dense_sigma_iod = 0.2;
  return p;
}

bool shape_method_needs_database(ShapeMethod method) {
  return method == ShapeMethod::kMean || method == ShapeMethod::kRegions ||
         method == ShapeMethod::kRegionsFit;
}

ShapeMethods::ShapeMethods(const ShapeReconstructor& regions, const LandmarkFitter& fitter,
                           ShapeMethodParams params)
    : regions_(&regions),
      mean_head_(regions.database().mean_head()),
      fitter_(fitter),
      params_(params) {}

ShapeMethods::ShapeMethods(const LandmarkFitter& fitter, ShapeMethodParams params)
    : regions_(nullptr), fitter_(fitter), params_(params) {}

MethodShape ShapeMethods::reconstruct(ShapeMethod method,
                                      const std::vector<FaceView>& views) const {
  if (views.empty()) throw Error("shape reconstruction: no views");
  if (!regions_ && shape_method_needs_database(method))
    throw Error(std::string("shape method '") + shape_method_name(method) +
                "' needs the head database");
  const auto t0 = std::chrono::steady_clock::now();
  MethodShape out;
  const FaceView& frontal = views.front();
  switch (method) {
    case ShapeMethod::kMean:
      out.vertices = mean_head_;
      break;
    case ShapeMethod::kRegions:
      out.regions =
          regions_->reconstruct(frontal.image, frontal.landmarks.points, frontal.intrinsics);
      out.vertices = out.regions->vertices;
      break;
    case ShapeMethod::kFit:
      out.fit = fitter_.fit(views, params_.fit);
      out.vertices = fitter_.shape(out.fit->coeffs);
      break;
    case ShapeMethod::kRobustFit:
      out.fit = fitter_.fit(views, params_.robust);
      out.vertices = fitter_.shape(out.fit->coeffs);
      break;
    case ShapeMethod::kDenseFit:
      out.fit = fitter_.fit(views, params_.dense);
      out.vertices = fitter_.shape(out.fit->coeffs);
      break;
    case ShapeMethod::kPhotoFit: {
      out.fit = fitter_.fit(views, params_.robust);
      const std::vector<float> x = fitter_.shape(out.fit->coeffs);
      // The texture stage's cameras for the fitted head, the side views aligned on the
      // frontal one's detail: the photometric fit starts where the texture would.
      // Each view's camera is placed on the head as that view shows it, with its solved
      // expression: the points of a smile placed on the neutral head tilt and shift the
      // camera, which the photometric term then reads as identity.
      std::vector<TextureView> placed;
      for (size_t k = 0; k < views.size(); ++k) {
        std::vector<float> xk = x;
        if (params_.photo_cameras_with_expression && out.fit->expressions.size() == views.size())
          fitter_.model().add_expression(out.fit->expressions[k], xk);
        // The fit's own pose of the view starts the 68-point solve (it is near): the two
        // blind seeds are not needed.
        const HeadPose* guess =
            out.fit->poses.size() == views.size() ? &out.fit->poses[k] : nullptr;
        placed.push_back(texture_view(views[k], xk, fitter_.model(), guess));
      }
      ViewSamplingCache sampled;  // the alignment's bands and reference support, reused
      if (placed.size() > 1) align_view_cameras(fitter_.model(), x, placed, 0, {}, &sampled);
      out.fit->coeffs = refine_identity_photometric(fitter_.model(), fitter_, *out.fit, x, placed,
                                                    params_.photo, &sampled)
                            .coeffs;
      out.vertices = fitter_.shape(out.fit->coeffs);
      break;
    }
    case ShapeMethod::kRegionsFit: {
      out.regions =
          regions_->reconstruct(frontal.image, frontal.landmarks.points, frontal.intrinsics);
      // The regions' head seen through the identity basis is the prior mean; only the
      // fit's change of coefficients is added, so the detail outside the basis stays.
      const Eigen::VectorXd c_regions = fitter_.project_shape(out.regions->vertices);
      out.fit = fitter_.fit(views, params_.fit, c_regions);
      out.vertices = fitter_.add_identity(out.regions->vertices, out.fit->coeffs - c_regions);
      break;
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace headcast
