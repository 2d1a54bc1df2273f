#pragma once
// The shape reconstruction methods `headcast reconstruct --method` offers and
// docs/EVALUATION.md compares, behind one call:
//   mean         the database's average head (the floor any method must beat);
//   regions      the paper's method (ShapeReconstructor: regions matched against the
//                database, blended, stitched and morphed onto the frontal landmarks);
//   fit          a landmark-only fit of the ICT identity modes over all views
//                (LandmarkFitter, the approach of eos);
//   regions-fit  the paper's head as the prior mean of the landmark fit over all views,
//                so the ±30 degree landmarks correct the depth the frontal image cannot
//                show while the regions keep the identity the landmarks miss;
//   robust-fit   ours, the default: the multi-view fit with a noise model of the landmark
//                detector measured per facial part (dlib's brows are twice as far off as
//                its eye corners) and in proportion to the face, so unreliable points
//                pull less and the identity prior holds where the landmarks cannot tell.
//   dense-fit    robust-fit over the mesh landmarker's 468 points where a view has them
//                (placed on the ICT shape by data/mediapipe/ict_correspondence.txt), the
//                68 points elsewhere: seven times the evidence of the same views.
// All return vertices in the model's frame (cm); views[0] is the frontal view.
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/fitting/landmark_fit.h"
#include "core/photometric/photo_identity.h"
#include "core/shape/shape_reconstructor.h"

namespace headcast {

enum class ShapeMethod { kMean, kRegions, kFit, kRegionsFit, kRobustFit, kDenseFit, kPhotoFit };

// Chosen by the evaluation (docs/EVALUATION.md): lowest shape error on both the in-model
// and the out-of-model test heads.
constexpr ShapeMethod kDefaultShapeMethod = ShapeMethod::kRobustFit;

const char* shape_method_name(ShapeMethod method);
// "mean", "regions", "fit", "regions-fit", "robust-fit", "dense-fit", "photo-fit"; throws Error naming the valid ones otherwise.
ShapeMethod parse_shape_method(const std::string& name);
std::vector<std::string> shape_method_names();
// mean, regions and regions-fit need the head database; the fits alone do not.
bool shape_method_needs_database(ShapeMethod method);

struct MethodShape {
  std::vector<float> vertices;          // V*3, cm, model frame
  std::optional<ShapeResult> regions;   // the paper's intermediate results (regions, regions-fit)
  std::optional<LandmarkFitResult> fit; // the fit's poses and residual (the fits)
  double seconds = 0;
};

struct ShapeMethodParams {
  // fit and regions-fit: every landmark equally reliable (eos' model).
  LandmarkFitParams fit = uniform_fit_params();
  // robust-fit: dlib's measured per-part reliability.
  LandmarkFitParams robust = robust_fit_params();
  // dense-fit: robust-fit with the 468 points where there are any.
  LandmarkFitParams dense = dense_fit_params();
  // photo-fit: robust-fit, then the identity and the side cameras refined on the views'
  // photo-consistency (core/photometric/photo_identity.h).
  PhotoIdentityParams photo;
  // photo-fit places the views' cameras before the photometric fit: each view's camera found
  // on the head with that view's solved expression (texture_view), not on the neutral head,
  // whose mouth and cheeks a smile's points do not fit (docs/EVALUATION.md).
  bool photo_cameras_with_expression = true;

  static LandmarkFitParams uniform_fit_params();
  static LandmarkFitParams robust_fit_params();
  static LandmarkFitParams dense_fit_params();
};

class ShapeMethods {
 public:
  // Keeps references to the reconstructor and the fitter.
  ShapeMethods(const ShapeReconstructor& regions, const LandmarkFitter& fitter,
               ShapeMethodParams params = {});
  // Without a database: only the methods that do not need one (reconstruct throws Error
  // naming the method for the others), so a fit needs no database to be built or loaded.
  explicit ShapeMethods(const LandmarkFitter& fitter, ShapeMethodParams params = {});

  // views: frontal first, then any side views; their 68 points and intrinsics are used,
  // and the frontal image (by regions). Throws Error on bad input (no views, no frontal
  // image for regions).
  MethodShape reconstruct(ShapeMethod method, const std::vector<FaceView>& views) const;

 private:
  const ShapeReconstructor* regions_;  // null: no database
  std::vector<float> mean_head_;       // the database's mean head, computed once (empty: no database)
  const LandmarkFitter& fitter_;
  ShapeMethodParams params_;
};

}  // namespace headcast
