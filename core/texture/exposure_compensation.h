#pragma once
// Gain and white balance between the views, solved on the surface they share, before the
// views are blended (issue 11). Cameras set exposure and white balance per shot, so the
// same cheek comes out brighter or warmer in one view than in the next; blended as they
// are, that shows as a step or a smear where one view's weight takes over from another's.
//
// Skin is close to Lambertian: under the same lights a surface point has the same colour
// from every direction, so the ratio of two views' colours at the points both see well is
// the ratio of their gains (per channel: exposure times white balance). Per channel c
// and pair of views (a, b) sharing enough points, d_ab = median over the points of
// log I_a - log I_b (the median ignores specular highlights, which do depend on the
// view, and the odd misregistered point); then the log gains l_k solve, in the least
// squares sense weighted by the number of shared points,
//     l_a - l_b = -d_ab   for every such pair,   l_reference = 0,
// so the views are brought to the reference view's exposure (the frontal view, which also
// sets the skin tone) and three views that disagree pairwise get the best compromise.
#include <vector>

#include "core/texture/texture_types.h"

namespace headcast {

class FaceModel;

// ExposureParams: texture_types.h (part of TextureParams).

struct ViewGains {
  std::vector<cv::Vec3f> gain;     // per view, BGR factors onto the reference's exposure
  std::vector<int> shared_points;  // per view, points it shares with the views it was solved with
  size_t reference = 0;
};

// Throws Error if the mesh has the wrong size, a view is not 8-bit BGR or reference is
// not a view.
ViewGains solve_view_gains(const FaceModel& model, const std::vector<float>& mesh_vertices_cm,
                           const std::vector<TextureView>& views, size_t reference,
                           const ExposureParams& params = {});

// The views with their images multiplied by the gains (saturating); views whose gain is
// 1 keep their image (shared, not copied).
std::vector<TextureView> apply_view_gains(const std::vector<TextureView>& views,
                                          const ViewGains& gains);

}  // namespace headcast
