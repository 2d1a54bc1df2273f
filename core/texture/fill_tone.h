#pragma once
// The fill continues the photo's tone. Where no view saw the face (the temples, under the
// jaw, the far cheek of a side view's gap), the face tile takes the model's average skin
// shifted to the person's median colour (skin_tone.h); next to the photo part that
// single shift is off by the local tone (shading, flush, the photos' exposure at the
// periphery), and the seam shows (seam_score.h measured 7-9 CIEDE2000 on the evaluation's
// heads, where about 2.3 is just noticeable).
//
// So the low-frequency difference between the photo part and the fill, measured on a
// coarse grid where the photos are fully used (alpha >= 99 %), is carried into the fill by
// push-pull interpolation relaxed towards the membrane (Laplace) solution at each level
// (exact on the photo cells, smooth beyond them), fading out with the distance to the
// photo part (a Gaussian of `sigma`, a fraction of the tile side) and at the head border
// (where the face tile meets the plain head tile's colour). Next to the photo part the
// photo's colour itself is carried on instead (colour_reach below). Fine texture stays
// the average skin's; only its tone changes.
#include <opencv2/core.hpp>

#include "core/texture/skin_tone.h"

namespace headcast {

struct FillToneParams {
  bool enabled = true;
  float sigma =
      0.1f;        // the continuation's reach, fraction of the tile side (tuned: docs/TEXTURE.md)
  int grid = 256;  // the low-frequency grid (at most the tile size)
  // Next to the photo part the fill continues the photo's colour, not its difference
  // from the average: over a Gaussian of colour_reach; within edge_reach of the photo
  // cells as the nearest one's colour, beyond as the membrane's (fractions of the tile
  // side; tuned on the evaluation's tuning heads, docs/EVALUATION.md). 0: off.
  float colour_reach = 0.04f, edge_reach = 0.03f;
  int relax = 8;  // Jacobi sweeps per pyramid level towards the membrane (0: plain push-pull)
};

// fill_out (CV_8UC3, face_bgr's size) = tone(average) + the photo part's continued tone
// difference, times border_ramp (CV_32F, any size: scaled; 0 at the head border, 1
// inside). face_bgr: the photo part (valid where alpha > 0); alpha: CV_8U photo weight.
void continue_photo_tone(const cv::Mat& face_bgr, const cv::Mat& alpha, const cv::Mat& average,
                         const ToneShift& tone, const cv::Mat& border_ramp,
                         const FillToneParams& params, cv::Mat& fill_out);

// image += the grid `low` scaled up to the image's size as cv::resize's INTER_LINEAR does
// (pixel centres, the border clamped), saturated to bytes: the fill's tone difference
// added to the 2048² fill in one pass (cv::resize into CV_16SC3 and cv::add of mixed types
// took ~20 % of a texture build's instructions). Within one level of the two OpenCV calls
// (their fixed-point weights round differently). low: CV_16SC3; image: CV_8UC3.
void add_upsampled(const cv::Mat& low, cv::Mat& image);

// The fill's low-resolution grid of the photo part: per cell of `grid`, the mean of the photo
// over its fully used texels (alpha >= 253; the others count as black), the mean of that
// mask (255 = all used) and the mean of the fill, all bytes, as cv::resize's INTER_AREA of
// the masked photo, the mask and the fill gives them; in one pass where the grid divides the
// image (the 2048² tile into 256² cells: the three resizes, the masked copy and its zeroed
// image were ~14 % of a texture build's instructions), by those calls otherwise.
void cell_means(const cv::Mat& photo, const cv::Mat& alpha, const cv::Mat& fill, cv::Size grid,
                cv::Mat& photo_lo, cv::Mat& used_lo, cv::Mat& fill_lo);

}  // namespace headcast
