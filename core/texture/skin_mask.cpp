#include "core/texture/skin_mask.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/texture/skin_tone.h"           // face_skin_mask
#include "core/texture/texture_evaluation.h"  // landmark_hull_mask

namespace headcast {

cv::Mat skin_mask(const TextureView& v, const cv::Mat& depth, const SkinMaskParams& p) {
  if (v.image.type() != CV_8UC3 || v.image.empty())
    throw Error("skin mask: the view is not an 8-bit BGR image");
  const cv::Size size = v.image.size();
  cv::Mat ycc;
  cv::cvtColor(v.image, ycc, cv::COLOR_BGR2YCrCb);
  cv::Mat clipped;
  cv::inRange(v.image, cv::Scalar(0, 0, 0),
              cv::Scalar(p.clip_level - 1, p.clip_level - 1, p.clip_level - 1),
              clipped);  // 255 = not clipped

  // The skin model from the cheeks and nose.
  const cv::Mat cheeks = face_skin_mask(size, v.landmarks) & clipped;
  std::vector<float> lumas;
  double s[2] = {0, 0}, ss[3] = {0, 0, 0};
  for (int y = 0; y < size.height; ++y) {
    const uint8_t* m = cheeks.ptr<uint8_t>(y);
    const cv::Vec3b* c = ycc.ptr<cv::Vec3b>(y);
    for (int x = 0; x < size.width; ++x) {
      if (!m[x]) continue;
      lumas.push_back(c[x][0]);
      const double cr = c[x][1], cb = c[x][2];
      s[0] += cr, s[1] += cb;
      ss[0] += cr * cr, ss[1] += cr * cb, ss[2] += cb * cb;
    }
  }
  const double n = static_cast<double>(lumas.size());
  if (n < 50) throw Error("skin mask: the face shows too little skin to learn its colour from");
  std::nth_element(lumas.begin(), lumas.begin() + lumas.size() / 2, lumas.end());
  const double luma = std::max(1.0f, lumas[lumas.size() / 2]);
  const double mr = s[0] / n, mb = s[1] / n;
  // Covariance, with a floor of 1.5 levels of deviation: a render or a very even skin has
  // almost none, and JPEG noise alone moves chroma by about that.
  const double vrr = std::max(ss[0] / n - mr * mr, 2.25), vbb = std::max(ss[2] / n - mb * mb, 2.25);
  const double vrb = ss[1] / n - mr * mb;
  const double det = std::max(vrr * vbb - vrb * vrb, 1e-6);
  const double irr = vbb / det, ibb = vrr / det, irb = -vrb / det;
  const double limit2 = double(p.max_chroma_sigma) * p.max_chroma_sigma;
  const double lo = p.min_luma * luma, hi = p.max_luma * luma;

  cv::Mat out = landmark_hull_mask(size, v.landmarks) & clipped;
  for (int y = 0; y < size.height; ++y) {
    uint8_t* o = out.ptr<uint8_t>(y);
    const uint8_t* nc = clipped.ptr<uint8_t>(y);
    const cv::Vec3b* c = ycc.ptr<cv::Vec3b>(y);
    const float* d = depth.empty() ? nullptr : depth.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      if (d != nullptr && !std::isfinite(d[x])) {
        o[x] = 0;  // not on the mesh
        continue;
      }
      if (o[x] || !nc[x]) continue;  // inside the hull (kept), or clipped (rejected)
      if (c[x][0] < lo || c[x][0] > hi) continue;
      const double dr = c[x][1] - mr, db = c[x][2] - mb;
      if (irr * dr * dr + 2 * irb * dr * db + ibb * db * db <= limit2) o[x] = 255;
    }
  }
  return out;
}

}  // namespace headcast
