#pragma once
// How well a texture reproduces the frames it was made from: the textured mesh is
// rendered back into each view (same camera, unlit, so the texture's colours appear as
// they are: the frames' lighting is baked into the texture) and compared with the frame
// inside the face (the hull of its 68 landmarks) by SSIM and PSNR.
#include <opencv2/core.hpp>
#include <vector>

#include "core/render/rasterizer.h"
#include "core/texture/texture_types.h"

namespace headcast {

class FaceModel;

// The mesh with `face_bgr` on the face sub-geometry (tile 0) and options.albedo on the
// other visible parts (skin of tile 1, eyeballs), drawn with `options` (lights etc.;
// options.texture is ignored). The eyeballs' UVs also lie in [0, 1], so they are moved
// out of tile 0 for the render rather than showing the face texture.
cv::Mat render_textured_head(const FaceModel& model, const std::vector<float>& mesh_vertices_cm,
                             const cv::Mat& face_bgr, const Camera& camera, RenderOptions options);
// The same, unlit: ambient 1, no lights.
cv::Mat render_texture_unlit(const FaceModel& model, const std::vector<float>& mesh_vertices_cm,
                             const cv::Mat& face_bgr, const Camera& camera);

// The avatar's textures in one image, so that one render pass draws them all: the face
// tile, the head tile and the eyeballs' texture side by side (each at the face tile's
// size), the model's UVs moved into their panel; the other parts (teeth, gums, shells) off
// every panel, in `albedo` (the skin colour). Throws Error if a texture is missing.
struct TextureAtlas {
  cv::Mat bgr;
  std::vector<float> uv;  // model.uv() moved into the panels
  cv::Vec3f albedo;       // BGR 0..1
};
TextureAtlas texture_atlas(const FaceModel& model, const TextureResult& tex);

// The whole avatar as a viewer shows it (face, head, eyes), drawn with `options`, and unlit.
cv::Mat render_avatar(const FaceModel& model, const std::vector<float>& mesh_vertices_cm,
                      const TextureAtlas& atlas, const Camera& camera, RenderOptions options);
cv::Mat render_avatar_unlit(const FaceModel& model, const std::vector<float>& mesh_vertices_cm,
                            const TextureAtlas& atlas, const Camera& camera);

// CV_8U, 255 inside the convex hull of the landmarks.
cv::Mat landmark_hull_mask(cv::Size size, const Landmarks2d& landmarks);

// The landmarks' bounding box grown by margin pixels, within an image of that size. A pass
// that samples a view only inside its landmark hull needs its z-buffer and filtered images
// only there: with a margin beyond its filters' reach, working in this window gives the
// same values at the hull's pixels as working on the whole image.
cv::Rect landmark_window(cv::Size size, const Landmarks2d& landmarks, int margin);

// Mean SSIM (Wang et al. 2004: 11x11 Gaussian window, sigma 1.5, K1 0.01, K2 0.03, on
// the grey images) over the pixels where mask != 0.
double masked_ssim(const cv::Mat& a_bgr, const cv::Mat& b_bgr, const cv::Mat& mask);
// PSNR (dB, peak 255) over the BGR values where mask != 0; 99 if identical.
double masked_psnr(const cv::Mat& a_bgr, const cv::Mat& b_bgr, const cv::Mat& mask);

struct ViewScore {
  double ssim = 0, psnr = 0;
  int pixels = 0;
};
struct TextureScore {
  std::vector<ViewScore> views;
  double ssim = 0, psnr = 0;  // means over the views
};

// Renders the textured mesh into every view (its camera) and scores the landmark hull:
// the face tile alone (the eyes and everything else in a flat grey), and the whole avatar.
TextureScore evaluate_texture(const FaceModel& model, const std::vector<float>& mesh_vertices_cm,
                              const cv::Mat& face_bgr, const std::vector<TextureView>& views);
TextureScore evaluate_avatar(const FaceModel& model, const std::vector<float>& mesh_vertices_cm,
                             const TextureAtlas& atlas, const std::vector<TextureView>& views);

}  // namespace headcast
