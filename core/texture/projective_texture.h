#pragma once
// The projective texture mode: every texel of the face tile is a point on the
// reconstructed mesh; it takes its colour from the views that see it.
//
// Per face triangle and view, the texel -> image map is the triangle's plane seen by a
// pinhole: a 3x3 homography whose third row is the texel's camera depth, so the texel
// loop needs no 3D point of its own (view_blend.h). Per texel and view:
//   * visible: in front of the view's z-buffer of the same mesh (core/render), within a
//     tolerance;
//   * weight: a ramp of cos(normal, direction to the camera), interpolated from the
//     vertices, times a falloff near the view's silhouette, depth edges and image border
//     (where a small error of the mesh or the camera puts background or the wrong
//     surface under the texel);
// and the views are blended by these weights (optionally sharpened towards the best
// view: ProjectiveParams::sharpness). What no view sees is filled by the
// caller (texture_builder) with the shifted average texture.
#include <cstdint>
#include <mutex>
#include <opencv2/core.hpp>
#include <vector>

#include "core/render/rasterizer.h"
#include "core/texture/face_uv.h"
#include "core/texture/texture_types.h"

namespace headcast {

class FaceModel;

// A view's z-buffer (CV_32F camera depth, +inf where empty) and its per-pixel weight
// (CV_32F 0..1: the silhouette, depth-edge and border falloff), plus scratch space.
struct ViewVisibility {
  cv::Mat depth, pixel_weight;
  cv::Mat skin;                          // the view's skin mask (params.skin_only), else empty
  cv::Mat good, edges, dist, edge_dist;  // scratch
};

// What a partial texture learnt about one view and can hand on (the hair estimate wants
// the frontal view's): its z-buffer of the visible surface (render_depth) and its skin
// mask (skin_mask.h; empty without ProjectiveParams::skin_only or where it could not be
// learnt).
struct ViewEvidence {
  cv::Mat depth, skin;
};

// Fills `out` for the mesh seen by the camera, reusing its buffers where they fit.
void view_visibility(const MeshView& mesh, const Camera& camera, const ProjectiveParams& params,
                     ViewVisibility& out);

// The projective texel loop for any triangle mesh. surface: the triangles to texture
// (texel_corners: 3 per triangle, in texels of a layout that corner_scale maps onto the
// work_size square); normals: unit vertex normals (V*3) of surface.vertices; occluders:
// what the views' z-buffers hold (same vertex array). Outputs as partial_texture below;
// scratch keeps the per-view buffers between calls.
void project_views(const MeshView& surface, const std::vector<cv::Point2f>& texel_corners, float corner_scale,
                   const std::vector<float>& normals, const MeshView& occluders,
                   const std::vector<TextureView>& views, const ProjectiveParams& params, int work_size,
                   std::vector<ViewVisibility>& scratch, cv::Mat& colour, cv::Mat& coverage,
                   double* seconds_views = nullptr);

// The face tile of the ICT model.
class ProjectiveTexturer {
 public:
  // Keeps references to both; they must outlive the texturer.
  ProjectiveTexturer(const FaceModel& model, const FaceUvLayout& layout);

  // The partial texture, work_size squared (the layout scaled; see TextureParams::
  // max_texels_per_pixel): colour (CV_8UC3, undefined where coverage is 0) and coverage
  // (CV_8U, view_blend.h). seconds_views, if given, receives the time spent on the
  // views' z-buffers; evidence, if given, a copy of view evidence_view's z-buffer and skin
  // mask. Throws Error if the mesh has the wrong size or a view is not an 8-bit BGR image
  // with a camera of its size.
  void partial_texture(const std::vector<float>& mesh_vertices_cm, const std::vector<TextureView>& views,
                       const ProjectiveParams& params, int work_size, cv::Mat& colour, cv::Mat& coverage,
                       double* seconds_views = nullptr, size_t evidence_view = 0,
                       ViewEvidence* evidence = nullptr) const;

 private:
  struct Workspace {
    std::vector<ViewVisibility> views;
  };
  const FaceModel& model_;
  const FaceUvLayout& layout_;
  std::vector<int32_t> face_triangles_;  // vertex triples of layout_.triangles (for normals)
  // Vertex triples of what the views' z-buffers hold: the visible surface (skin, sockets,
  // eyeballs; head_render.h). A list rather than a mask over all triangles, because the
  // renderer computes normals over every triangle it is given.
  std::vector<int32_t> occluders_;
  // Buffers kept between calls (fresh pages are expensive, large_buffers.h); a call that
  // finds them in use by another thread works with its own.
  mutable std::mutex workspace_mutex_;
  mutable Workspace workspace_;
};

}  // namespace headcast
