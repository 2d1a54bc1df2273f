#pragma once
// Photometric alignment of the views' cameras before texturing (issues 10 and 11).
//
// Each view's camera comes from PnP on its detected landmarks, a few pixels off: the
// same cheek, brow or lip edge then lands on different texels from different views, so
// the blended texture smears and no one texture renders back into every photo. A surface
// point must look the same in every view that sees it, so the side views' cameras are
// refined until the head's surface, sampled through them, shows the reference (frontal)
// view's local detail at the same places:
//
//   minimise over (w_k, d_k), a small rotation and translation of camera k (applied in its
//   own frame, X_c -> X_c + w_k x X_c + d_k):
//     sum_i rho( s_k * H_k(pi_k(X_i)) - H_0(pi_0(X_i)) ) / sigma^2 + |w_k / w_sd|^2 + |d_k /
//     d_sd|^2
//
// over the face vertices X_i that both views see well (z-buffer, facing the camera,
// inside both landmark hulls, clear of the silhouette). H is the grey image band-passed
// (a difference of Gaussians): the lights differ from view to view, and skin's shading
// is smooth where its detail is not. s_k matches the views' contrast; rho is Huber's
// (the odd specular highlight or misregistered point) with sigma measured from the
// residuals (their MAD) at the start; the prior keeps the camera near the landmarks'
// answer. Gauss-Newton, coarse (wide band) to fine. A view is left as it was when the
// cost does not go down or it would move the head more than max_shift_px.
#include <vector>

#include "core/texture/texture_types.h"

namespace headcast {

class FaceModel;
class ViewSamplingCache;

struct ViewAlignmentParams {
  // Band-pass of the grey image per level, coarse to fine: Gaussian sigmas (px) of the
  // detail kept and of the shading removed.
  std::vector<double> detail_sigma_px{2.0, 1.0};
  double shading_sigma_px = 6.0;
  int iterations_per_level = 8;
  float min_cos = 0.35f;         // both views see the point at most ~70 degrees off
  double huber_k = 1.345;        // in units of sigma
  double rotation_sd_deg = 2.0;  // the prior: how far the landmarks' camera may be off
  double translation_sd_cm = 0.5;
  double max_shift_px = 8.0;  // mean face displacement beyond which a result is refused
  int min_points = 200;       // shared points needed to align a view
};

struct ViewAlignment {
  // Per view: mean image displacement (px) of its shared points by the refinement (0: not
  // moved, the reference or refused), the points used, and the robust cost before/after.
  std::vector<double> shift_px;
  std::vector<int> points;
  std::vector<double> cost_before, cost_after;
  // The robust spread (1.4826 MAD, grey levels of the finest band) of the view's residuals
  // against the reference at its final camera: how well the two agree on this head.
  std::vector<double> residual_sd;
};

// Refines views[k].camera for every k != reference in place (yaw_deg, which only ranks the
// views, is kept). cache: where the views' bands and supports are kept for a photometric
// fit that follows on the same views (photo-fit); none: made here and dropped. Throws Error
// if the mesh has the wrong size or a view's camera is not the size of its image.
ViewAlignment align_view_cameras(const FaceModel& model, const std::vector<float>& vertices_cm,
                                 std::vector<TextureView>& views, size_t reference,
                                 const ViewAlignmentParams& params = {},
                                 ViewSamplingCache* cache = nullptr);

}  // namespace headcast
