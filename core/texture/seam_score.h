#pragma once
// How visible the edge of the photo part of the face texture is: where the texels the
// views saw meet the ones filled from the (tone-shifted) average skin. Issue 11 asks for at
// most 3 (CIEDE2000; about 2.3 is a just-noticeable difference).
//
// Pairs: every texel inside the photo part (alpha >= 99 %) within `band` of the fill
// (alpha <= 1 %), with the fill texel nearest to it, both inside the face chart; `band`
// (a fraction of the tile's side) must reach across the feathered blend (TextureParams::
// feather, 0.015). The texture is blurred first (Gaussian, blur_sigma, also a fraction of
// the side) so that the score measures the tone on either side, not the pores and brows
// that differ texel to texel anyway.
#include <opencv2/core.hpp>

namespace headcast {

// CIEDE2000 colour difference (Sharma, Wu, Dalal 2005) between two CIE L*a*b* colours, and
// between two sRGB colours given as BGR bytes (D65).
double ciede2000_lab(const cv::Vec3d& lab1, const cv::Vec3d& lab2);
double ciede2000(const cv::Vec3b& bgr1, const cv::Vec3b& bgr2);

struct SeamScore {
  double mean_de = 0;  // mean CIEDE2000 over the pairs
  double p95_de = 0;
  int pairs = 0;  // 0: the texture has no photo/fill boundary inside the chart
};

// face_bgr: the face tile; photo_alpha: CV_8U, how much of each texel is photo (255) or fill
// (0) (TextureResult::photo_alpha); chart: CV_8U, 255 inside the face chart (FaceUvLayout).
// All the same size. Throws Error otherwise.
SeamScore seam_score(const cv::Mat& face_bgr, const cv::Mat& photo_alpha, const cv::Mat& chart,
                     double band = 0.025, double blur_sigma = 0.0015);

}  // namespace headcast
