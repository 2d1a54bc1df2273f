#pragma once
// Texture creation for `headcast reconstruct` (paper section 2.6 and the projective
// mode): the face tile from the frames, the head tile, the eyes, material colours.
//
//   TextureBuilder builder(model, params);            // once: layout, average texture, ...
//   TextureResult tex = builder.build(mesh_cm, views);  // per person
//
// Both methods make a partial texture from the frames (paper_texture.h,
// projective_texture.h); the rest is shared: the person's median skin colour from the
// frontal frame (the view with the smallest |yaw|), the average texture shifted onto it
// (skin_tone.h), and the partial texture blended over it with feathered edges
// (texture_compose.h) and faded out towards the head border, where the face tile meets
// the plain head tile.
#include <memory>
#include <mutex>
#include <vector>

#include "core/texture/face_uv.h"
#include "core/texture/paper_texture.h"
#include "core/texture/projective_texture.h"
#include "core/texture/texture_types.h"

namespace headcast {

class FaceModel;

class TextureBuilder {
 public:
  // Precomputes everything that depends only on the model and the parameters (about
  // 0.4 s at 2048). Keeps a reference to the model. Throws Error on bad parameters.
  TextureBuilder(const FaceModel& model, const TextureParams& params = {});

  // views: at least one (the frontal frame); paper: frontal, ~+30 and ~-30 degrees yaw.
  // Throws Error if the mesh has the wrong size, there is no view, or a view's image
  // is not 8-bit BGR or shows too little skin to measure its colour.
  TextureResult build(const std::vector<float>& mesh_vertices_cm, const std::vector<TextureView>& views) const;

  const TextureParams& params() const { return params_; }
  const FaceUvLayout& layout() const { return layout_; }
  const cv::Mat& average_texture() const { return average_; }
  const PaperTriangulation& paper_triangulation() const { return paper_; }
  // The size the photo part is computed at for these views (TextureParams::min_texels_per_pixel).
  int work_size(const std::vector<TextureView>& views) const;

 private:
  const FaceModel& model_;
  TextureParams params_;
  FaceUvLayout layout_;
  cv::Mat average_;          // the average texture (before the shift)
  std::vector<cv::Mat> average_small_;  // average_ at size / 2^k, k = 1..3
  cv::Vec3b average_median_;  // its per-channel median over the UV skin area
  std::vector<cv::Mat> not_chart_;  // 255 where no face triangle is drawn, at size / 2^k
  cv::Mat border_ramp_;      // coarse ramp: 0 at the head border, 1 inside (CV_32F)
  cv::Mat eyes_;
  EyeTextureLayout eye_layout_;  // repainted with each avatar's eye colours
  cv::Mat strands_;              // the hair's strand pattern (hair.h)
  std::vector<int32_t> visible_triangles_;  // the surface a camera sees (image_band.h)
  cv::Mat outside_cells_;                   // layout_.outside on the feather's grid
  PaperTriangulation paper_;
  std::unique_ptr<ProjectiveTexturer> projective_;
  // Work buffers kept between builds (large_buffers.h); a build that finds them in use
  // by another thread allocates its own.
  struct Workspace {
    cv::Mat colour, sharpened, coverage, alpha, alpha_full, scratch, fill;
  };
  mutable std::mutex workspace_mutex_;
  mutable Workspace workspace_;
};

// One-shot convenience (builds a TextureBuilder each call: prefer the class when
// texturing several heads).
TextureResult build_texture(const FaceModel& model, const std::vector<float>& mesh_vertices_cm,
                            const std::vector<TextureView>& views, const TextureParams& params = {});

}  // namespace headcast
