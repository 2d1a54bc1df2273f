#pragma once
// The paper's texture method (section 2.6), the landmark-only part: a fixed
// triangulation of the 68 landmark positions in the face tile (plus points that extend
// it over the forehead and below the jaw), and a piecewise-affine warp of each frame
// into the tile with it. The warped frames are blended into a partial texture; filling
// the rest with the shifted average texture is texture_builder's job, the same for both
// methods.
//
// Which frame paints which triangle: a frontal frame (|yaw| < frontal_yaw_deg) paints
// every triangle; a side frame only those on the side of the face it looks at (UV x of
// the triangle's centroid on that side of the nose line), and a triangle that is folded
// over in a frame (its orientation flips: hidden behind the nose, say) is never used. The
// frames that paint a triangle share it by how large each one sees it relative to its UV
// area (image area / UV area ~ cos(viewing angle) x scale^2: the landmark-only stand-in
// for the projective mode's cosine), raised to area_power. Weights are averaged onto the
// points and interpolated across each triangle, so one frame hands over to the next
// smoothly instead of at triangle edges.
#include <opencv2/core.hpp>
#include <vector>

#include "core/texture/face_uv.h"
#include "core/texture/texture_types.h"

namespace headcast {

// The 68 landmarks followed by the extension points (9 below the chin, 10 above the
// brows; PaperParams), built by the same affine combinations in any image.
std::vector<cv::Point2f> paper_points(const Landmarks2d& landmarks, const PaperParams& params);

struct PaperTriangulation {
  std::vector<cv::Point2f> uv_points;  // paper_points() of the layout's landmarks (texels)
  std::vector<cv::Vec3i> triangles;    // Delaunay of uv_points, made once
  float midline_x = 0;                 // texel x of the nose line (landmarks 28-31)
};

PaperTriangulation paper_triangulation(const FaceUvLayout& layout, const PaperParams& params);

// The partial texture, work_size squared (the triangulation's layout of size `size`
// scaled): colour (CV_8UC3, undefined where coverage is 0) and coverage (CV_8U,
// view_blend.h).
void paper_partial_texture(const PaperTriangulation& tri, int size, int work_size,
                           const std::vector<TextureView>& views, const PaperParams& params, cv::Mat& colour,
                           cv::Mat& coverage);

}  // namespace headcast
