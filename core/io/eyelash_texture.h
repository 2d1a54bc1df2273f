#pragma once
// The eyelashes' alpha texture (issue 11): strands on transparent ground, for a glTF
// `alphaMode: MASK` material. The ICT eyelashes are 2 x 6 thin cards (three layered cards
// per lid) that share UV tile 6; drawn opaque, each card is a dark band that reads as
// heavy eyeliner. With this texture only the strands are drawn and the lid shows
// between them.
//
// Layout found in the model's UVs (not hard-coded): every eyelash card is one run of
// covered texel rows in the tile; its root (the edge nearest the eyeball, measured on the
// ICT neutral head) is the run's top row (the larger model v), its tip the bottom row.
// Strands start at the root, spread across the card's width at a fixed spacing with a
// random jitter, lean and curl a little and taper towards their tips; lengths vary.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace headcast {

class FaceModel;

struct EyelashRecipe {
  int size = 512;              // texture side (tile 6), texels
  float spacing_px = 3.0f;     // mean distance between strand roots along a card
  float root_width_px = 1.6f;  // strand width at the root (tapers to ~1/3 at the tip)
  float min_length = 0.55f;    // strand length, fraction of the card's height: uniform in [min, 1]
  cv::Vec3b colour{22, 26, 34};  // BGR, sRGB: near-black brown
  uint32_t seed = 11;
};

// BGRA (CV_8UC4): colour everywhere (so that filtering at strand edges does not pull in a
// light fringe), alpha 255 on strands and 0 between them and off the cards. Throws Error
// if the model has no eyelash triangles or the size is outside 16..4096.
cv::Mat make_eyelash_texture(const FaceModel& model, const EyelashRecipe& recipe = {});

// The same, as PNG bytes (PNG keeps the alpha channel; JPEG has none).
std::vector<uint8_t> eyelash_texture_png(const FaceModel& model, const EyelashRecipe& recipe = {});

}  // namespace headcast
