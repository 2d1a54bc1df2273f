#pragma once
// What goes into and comes out of texture creation (core/texture/texture_builder.h).
#include <opencv2/core.hpp>
#include <vector>

#include "core/model/landmarks2d.h"
#include "core/render/camera.h"
#include "core/texture/eye_colour.h"
#include "core/texture/fill_tone.h"
#include "core/texture/skin_texture.h"

namespace headcast {

enum class TextureMethod {
  kPaper,       // paper 2.6: piecewise-affine warps of the frames by the landmarks
  kProjective,  // the mesh's texels projected into every view, z-buffer visibility
};
const char* texture_method_name(TextureMethod m);

// One input frame: the image, its 68 landmarks, and the camera that sees the
// reconstructed mesh as the image shows it (landmark_targets() / PnP), with the head's
// yaw in camera.h's convention (> 0: the camera sees more of the subject's right cheek).
struct TextureView {
  cv::Mat image;  // CV_8UC3 BGR
  Landmarks2d landmarks;
  Camera camera;
  double yaw_deg = 0;
};

struct PaperParams {
  // Extra points beyond the landmarks, so the warp reaches up the forehead and under the
  // chin. Forehead: each brow point moved up the face by forehead_extent times the
  // brows-to-chin distance (mean of 18-27 minus 9). Chin: jaw points 5-13 pushed away
  // from the landmarks' centroid by jaw_extent of their distance. Both are affine
  // combinations of landmarks, so they are built the same way in UV space and in every
  // image. The upper jaw (1-4, 14-17) gets none: frontal photos see it edge-on, and
  // anything beyond it is ear or background.
  float forehead_extent = 0.3f, jaw_extent = 0.1f;
  // Views whose |yaw| is below this use every triangle; others only the triangles on
  // the side of the face they look at (UV x of the centroid on that side of the nose line).
  double frontal_yaw_deg = 12;
  // Per view and triangle weight = (image area / UV area relative to the best view) ^ power:
  // the view that sees a triangle largest (least foreshortened) dominates.
  int area_power = 2;
  float saturation = 0.5f;  // best frame's weight that counts as fully covered
  int sharpness = 0;        // as ProjectiveParams::sharpness; 0: the plain weighted mean
};

// Which pixels of a view are skin (skin_mask.h).
struct SkinMaskParams {
  float max_chroma_sigma = 3.5f;
  float min_luma = 0.4f, max_luma = 1.7f;  // times the cheeks' median luma
  int clip_level = 250;                    // any channel at or above: a highlight, no colour
};

struct ProjectiveParams {
  // Weight per view = ramp(cos(angle between the normal and the direction to the
  // camera)): 0 below cos_floor, ((cos - floor) / (1 - floor)) ^ cos_power above.
  // Measured on the synthetic evaluation (docs/TEXTURE.md): power 1 beat 2 and 3, a floor
  // of 0.1 beat 0.2 and 0.3.
  float cos_floor = 0.1f;
  int cos_power = 1;
  // Weight falloff over this many pixels towards the rendered silhouette and the image
  // border (where the mesh and the photo disagree most and the background is a pixel
  // away), and, shorter, towards depth edges inside the head (neighbours more than
  // depth_edge_cm apart: lips against the mouth, nostrils), which a long falloff would
  // wipe off thin features.
  float silhouette_falloff_px = 6.f;
  float depth_edge_falloff_px = 2.f;
  float depth_edge_cm = 1.0f;
  // Blend weight = weight * (weight / best view's weight)^sharpness (view_blend.h): larger
  // lets the best view lead. 0, the plain weighted mean, scored best (docs/TEXTURE.md):
  // each input view prefers its own pixels, and the mean is the best compromise.
  int sharpness = 0;
  // A texel at depth z is occluded where the view's depth buffer holds d with
  // z > d * (1 + depth_tolerance_rel) + depth_tolerance_cm.
  float depth_tolerance_cm = 0.3f, depth_tolerance_rel = 0.005f;
  float saturation = 0.25f;  // best view's weight that counts as fully covered
  // Only skin pixels texture the face (skin_mask.h): hair, background and clothing off
  // the landmark hull get weight 0. false: every pixel on the mesh counts.
  bool skin_only = true;
  SkinMaskParams skin;
};

// Gain and white balance between the views (exposure_compensation.h).
struct ExposureParams {
  float min_cos = 0.5f;  // both views see a point at least this frontally
  // A pair sharing fewer points than this is not used (a view with no such pair keeps
  // gain 1). A 30 degree view of a 640x480 head shares ~1500 face vertices with the
  // frontal view.
  int min_points = 200;
  // Each image is box-blurred over this fraction of the view's eye distance (at least
  // 3x3) before sampling: the landmarks, and so the cameras, are a few pixels off.
  float blur_eye_fraction = 0.03f;
  float max_gain = 2.0f;  // solved gains are clamped to [1 / max_gain, max_gain]
};

// Hair colour on the scalp (hair.h).
struct HairParams {
  bool enabled = true;
  float skip_iod = 0.15f;      // the scan up the forehead starts this far above the brows (eye distances)
  int run_px = 3;              // non-skin pixels in a row that make a column's hairline
  float min_hair_iod = 0.25f;  // hair above the hairline at least this tall on the mesh
  float min_cover = 0.6f;      // and at least this fraction of it not skin
  float min_columns = 0.5f;    // fraction of the forehead's columns with a hairline: hair
  // The "hair" must differ from the image's outer frame (the wall) by this much (BGR levels,
  // Euclidean), or it is the background above a mesh taller than the head.
  float min_background_distance = 30.f;
  float band_cm = 0.8f;        // the hairline's soft edge on the mesh
  float strand_contrast = 0.12f;
};

struct TextureParams {
  int size = 2048;                  // face tile (tile 0) side, texels
  // The photo part of the face tile is computed at the coarsest size / 2^k (k <= 3) that
  // still gives every pixel of the sharpest view at least this many texels (measured
  // between the outer eye corners), and scaled up (pre-sharpened bilinear); the average
  // texture keeps the full size. Sampling a photo finer than that adds no detail, only time:
  // 640x480 views of a face at 55 cm have ~6 texels per pixel at 2048. 0: always
  // full size.
  float min_texels_per_pixel = 2.f;
  TextureMethod method = TextureMethod::kProjective;  // measured better: docs/TEXTURE.md
  int head_size = 256;              // tile 1 (head, neck, sockets): a plain skin tone
  int eye_size = 256;               // eyeball texture
  float feather = 0.015f;           // photo -> average blend band, fraction of size
  float inner_feather = 0.011f;     // the same around gaps enclosed by the photo part (texture_compose.h; tuned: docs/EVALUATION.md)
  int feather_downscale = 8;        // grid of the feather's distance transform
  PaperParams paper;
  ProjectiveParams projective;
  // Bring every view to the frontal view's exposure and white balance before blending
  // (exposure_compensation.h).
  bool compensate_exposure = true;
  ExposureParams exposure;
  // Also return how much of each face texel is photo (TextureResult::photo_alpha), for the
  // seam score (seam_score.h); off: a 4 MB copy at 2048 that the product does not need.
  bool keep_photo_alpha = false;
  SkinRecipe average;               // the average texture's recipe
  FillToneParams fill_tone;         // the fill continues the photo's tone (fill_tone.h)
  EyeColours eyes;
  // The iris and sclera colours from the frontal view (eye_colour.h); false: `eyes` as given.
  bool eye_colours_from_photo = true;
  EyeColourParams eye_colour;
  HairParams hair;
};

struct TextureResult {
  cv::Mat face_bgr;   // tile 0 ("skin" material), size x size
  cv::Mat head_bgr;   // tile 1 ("head" material), head_size x head_size
  cv::Mat eyes_bgr;   // "eyes" material (eyeballs' own UVs), eye_size x eye_size
  EyeColours eye_colours;  // what eyes_bgr was painted with (the photo's, where it showed them)
  bool eye_colours_measured = false;
  bool hair = false;           // the frontal view showed hair: the scalp has its colour (hair.h)
  cv::Vec3b hair_colour{0, 0, 0};
  // sRGB material colours (BGR) for the untextured primitives.
  cv::Vec3b skin, teeth{200, 222, 235}, gums{120, 110, 200};
  cv::Vec3b skin_median;  // the person's median skin colour (frontal view)
  TextureMethod method = TextureMethod::kProjective;
  // Build time, and the parts of it: the exposure compensation, the views' z-buffers
  // (projective only), the texel loop, and the skin tone, feathering and compositing.
  double seconds = 0, seconds_exposure = 0, seconds_views = 0, seconds_texels = 0, seconds_compose = 0;
  // Per view, the BGR gains applied before blending (all 1 without compensation).
  std::vector<cv::Vec3f> view_gains;
  // With TextureParams::keep_photo_alpha: CV_8U, size x size, the weight of the photos in
  // each face texel (255) against the filled average skin (0).
  cv::Mat photo_alpha;
};

}  // namespace headcast
