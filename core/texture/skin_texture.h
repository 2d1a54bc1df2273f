#pragma once
// Procedural textures, because the ICT model ships no albedo: the "average" skin
// texture of the face tile that fills whatever the photos do not show, and the eyeball
// texture. Deterministic (cv::RNG with a fixed seed), made once per texture size.
//
// Recipe of the face tile (all placed from the texel positions of the landmark
// vertices, so the features sit where the mesh has them):
//   * a uniform base skin tone with a low-frequency blotch field (+-3% brightness) and
//     high-frequency pore noise (+-2.5%, blurred to ~1 texel at 2048);
//   * redder cheeks (soft discs between the jaw line and the nose wings) and a slightly
//     redder nose tip, where real skin flushes;
//   * lips: the outer lip polygon (landmarks 49-60), feathered, in a lip colour;
//   * brows: thick strokes along landmarks 18-22 and 23-27, dark brown, feathered;
//   * a thin dark lash line along the upper lids (37-40, 43-46);
//   * a soft shade under the jaw line (the neck is usually a little darker);
//   * optional freckles (small random dark spots), used to make synthetic ground truth
//     with detail that shows misregistration;
//   * within `border_fade` of the head border everything fades to the base tone, which
//     is also the colour of the head/neck tile, so the two tiles meet without a seam.
#include <cstdint>
#include <opencv2/core.hpp>

#include "core/texture/face_uv.h"

namespace headcast {

class FaceModel;

// Colours are sRGB, in OpenCV's BGR order.
struct SkinRecipe {
  cv::Vec3b base{140, 166, 212};     // light-medium skin
  cv::Vec3b cheeks{120, 130, 210};   // flush
  cv::Vec3b lips{105, 105, 180};
  cv::Vec3b brows{45, 60, 85};
  cv::Vec3b lashes{40, 45, 60};
  float cheek_strength = 0.35f, nose_strength = 0.25f, lip_strength = 0.85f;
  float brow_strength = 0.8f, lash_strength = 0.6f, jaw_shade = 0.06f;
  float blotch = 0.03f, pores = 0.025f;
  int freckles = 0;                  // number of spots over the tile
  float border_fade = 0.03f;         // fraction of the tile size
  uint64_t seed = 0x5eed;
};

// The face tile (layout.size squared, CV_8UC3).
cv::Mat make_skin_texture(const FaceUvLayout& layout, const SkinRecipe& recipe = {});

struct EyeColours {
  cv::Vec3b sclera{225, 232, 238};  // white with a warm tint
  cv::Vec3b iris{45, 70, 105};      // brown
  cv::Vec3b pupil{20, 20, 22};
  float iris_radius_cm = 0.6f, pupil_radius_cm = 0.22f;
};

// The eyeballs' texture (their own UV layout, shared by both eyes; size squared,
// CV_8UC3): sclera, iris with a darker limbal ring and radial streaks, pupil, by the
// distance from the eye's forward axis (+z) on the neutral mesh, so that the opaque
// outer sphere shows the iris where the cornea is.
cv::Mat make_eye_texture(const FaceModel& model, int size, const EyeColours& colours = {});

// The same in two steps, so that the eyes can be repainted in other colours cheaply (the
// builder paints each avatar's from its frontal view, eye_colour.h): which part each texel
// is (by the radii of `colours`) and its shade factor, then the colours times the factor.
struct EyeTextureLayout {
  enum Part : uint8_t { kSclera = 0, kIris = 1, kPupil = 2 };
  cv::Mat part;    // CV_8U, Part
  cv::Mat factor;  // CV_32F
};
EyeTextureLayout eye_texture_layout(const FaceModel& model, int size, const EyeColours& colours = {});
cv::Mat paint_eye_texture(const EyeTextureLayout& layout, const EyeColours& colours);

}  // namespace headcast
