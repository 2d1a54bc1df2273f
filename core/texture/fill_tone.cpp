#include "core/texture/fill_tone.h"

#include <algorithm>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"

namespace headcast {
namespace {

// Values (CV_32FC3) known where weight (CV_32F, 0..1) is 1, smoothly filled elsewhere:
// pull the weighted values down a pyramid to 1x1, then push the coarser level's estimate
// back up into the cells each level does not know (Gortler et al.'s push-pull).
cv::Mat push_pull(const cv::Mat& values, const cv::Mat& weight) {
  if (values.rows <= 1 || values.cols <= 1) return values.clone();
  cv::Mat w3;
  cv::merge(std::vector<cv::Mat>{weight, weight, weight}, w3);
  cv::Mat sum = values.mul(w3), coarse_sum, coarse_w;
  const cv::Size half((values.cols + 1) / 2, (values.rows + 1) / 2);
  cv::resize(sum, coarse_sum, half, 0, 0, cv::INTER_AREA);
  cv::resize(weight, coarse_w, half, 0, 0, cv::INTER_AREA);
  cv::Mat coarse_w3, coarse_values;
  cv::merge(std::vector<cv::Mat>{coarse_w, coarse_w, coarse_w}, coarse_w3);
  cv::divide(coarse_sum, cv::max(coarse_w3, 1e-6f), coarse_values);
  cv::Mat filled = push_pull(coarse_values, cv::min(coarse_w * 4.0f, 1.0f));
  cv::Mat up;
  cv::resize(filled, up, values.size(), 0, 0, cv::INTER_LINEAR);
  return values.mul(w3) + up.mul(cv::Scalar::all(1) - w3);
}

}  // namespace

void continue_photo_tone(const cv::Mat& face_bgr, const cv::Mat& alpha, const cv::Mat& average,
                         const ToneShift& tone, const cv::Mat& border_ramp, const FillToneParams& p,
                         cv::Mat& fill_out) {
  if (face_bgr.type() != CV_8UC3 || average.type() != CV_8UC3 || alpha.type() != CV_8U ||
      face_bgr.size() != alpha.size() || face_bgr.size() != average.size() ||
      border_ramp.type() != CV_32F)
    throw Error(
        "fill tone: needs BGR photo and average textures, an 8-bit alpha of their size and a float "
        "ramp");
  tone.apply(average, fill_out);
  if (!p.enabled || p.sigma <= 0) return;
  const int n = std::min(p.grid, face_bgr.cols);
  const cv::Size grid(n, n);
  // The photo part's mean colour per grid cell, over its fully used texels.
  const cv::Mat used = alpha >= 253;
  cv::Mat photo_only(face_bgr.size(), CV_8UC3, cv::Scalar::all(0));
  face_bgr.copyTo(photo_only, used);
  cv::Mat photo_lo, weight_lo, fill_lo;
  cv::resize(photo_only, photo_lo, grid, 0, 0, cv::INTER_AREA);
  cv::resize(used, weight_lo, grid, 0, 0, cv::INTER_AREA);
  cv::resize(fill_out, fill_lo, grid, 0, 0, cv::INTER_AREA);
  photo_lo.convertTo(photo_lo, CV_32FC3);
  fill_lo.convertTo(fill_lo, CV_32FC3);
  weight_lo.convertTo(weight_lo, CV_32F, 1.0 / 255);
  // Cells mostly photo: their colour is the photo's (the zeros of the rest divided out).
  cv::Mat cells = weight_lo >= 0.9f, m;
  cells.convertTo(m, CV_32F, 1.0 / 255);
  const cv::Mat safe_w = cv::max(weight_lo, 1e-3f);
  std::vector<cv::Mat> photo_c(3), fill_c(3), diff_c(3);
  cv::split(photo_lo, photo_c);
  cv::split(fill_lo, fill_c);
  for (int c = 0; c < 3; ++c) diff_c[c] = (photo_c[c] / safe_w - fill_c[c]).mul(m);
  cv::Mat diff_lo;
  cv::merge(diff_c, diff_lo);
  // Push-pull: the difference, known on the photo cells, interpolated smoothly into the
  // others (exact on the photo cells, so the fill meets the photo part's tone at its edge).
  diff_lo = push_pull(diff_lo, m);
  // Fading with the distance to the photo part (Gaussian of sigma) and at the head border.
  cv::Mat not_photo = ~cells, dist;
  cv::distanceTransform(not_photo, dist, cv::DIST_L2, 3);
  const double sigma = std::max(1e-3, double(p.sigma) * n);
  cv::Mat fade;
  cv::exp(dist.mul(dist) * (-0.5 / (sigma * sigma)), fade);
  cv::Mat ramp;
  cv::resize(border_ramp, ramp, grid, 0, 0, cv::INTER_LINEAR);
  fade = fade.mul(ramp);
  cv::Mat fade3;
  cv::merge(std::vector<cv::Mat>{fade, fade, fade}, fade3);
  diff_lo = diff_lo.mul(fade3);
  cv::Mat diff;
  diff_lo.convertTo(diff_lo, CV_16SC3);
  cv::resize(diff_lo, diff, face_bgr.size(), 0, 0, cv::INTER_LINEAR);
  cv::add(fill_out, diff, fill_out, cv::noArray(), CV_8UC3);
}

}  // namespace headcast
