#include "core/texture/texture_compose.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "core/texture/large_buffers.h"

namespace headcast {

cv::Mat coarse_feather(const cv::Mat& coverage, const cv::Mat& ignore, float feather_px, int downscale,
                       cv::Mat& scratch) {
  CV_Assert(coverage.type() == CV_8U && downscale >= 1);
  CV_Assert(ignore.empty() || (ignore.type() == CV_8U && ignore.size() == coverage.size()));
  const cv::Size small((coverage.cols + downscale - 1) / downscale, (coverage.rows + downscale - 1) / downscale);
  create_large(scratch, coverage.rows, coverage.cols, CV_8U);
  cv::Mat& ok = scratch;
  cv::compare(coverage, 0, ok, cv::CMP_GT);
  if (!ignore.empty()) cv::bitwise_or(ok, ignore, ok);
  // An 8-bit area average is exactly 255 only where every texel of the cell is.
  cv::Mat cells;
  cv::resize(ok, cells, small, 0, 0, cv::INTER_AREA);
  cv::Mat dist;
  cv::distanceTransform(cells >= 255, dist, cv::DIST_L2, 3);
  // Minus one cell: a cell next to a partly covered one is 0 too, so the bilinear
  // scale-up never lifts a texel of an uncovered cell above zero.
  cv::Mat ramp = (dist - 1.0) * (downscale / std::max(1.f, feather_px));
  cv::min(cv::max(ramp, 0.0), 1.0, ramp);
  return ramp;
}

void compose_texture(cv::Mat& texture, const cv::Mat& coverage, const cv::Mat& coarse_ramp,
                     const cv::Mat& average, const cv::Mat& lut, cv::Mat& scratch) {
  CV_Assert(texture.type() == CV_8UC3 && average.type() == CV_8UC3 && coverage.type() == CV_8U);
  CV_Assert(texture.size() == coverage.size() && texture.size() == average.size());
  CV_Assert(lut.type() == CV_8UC3 && lut.total() == 256);
  // The ramp goes up as 8 bits (bilinear resize of 8-bit images is the fast path).
  cv::Mat ramp8;
  coarse_ramp.convertTo(ramp8, CV_8U, 255.0);
  create_large(scratch, texture.rows, texture.cols, CV_8U);
  cv::Mat& ramp = scratch;
  cv::resize(ramp8, ramp, texture.size(), 0, 0, cv::INTER_LINEAR);
  const cv::Vec3b* table = lut.ptr<cv::Vec3b>();
  for (int y = 0; y < texture.rows; ++y) {
    cv::Vec3b* t = texture.ptr<cv::Vec3b>(y);
    const cv::Vec3b* avg = average.ptr<cv::Vec3b>(y);
    const uint8_t* c = coverage.ptr<uint8_t>(y);
    const uint8_t* r = ramp.ptr<uint8_t>(y);
    for (int x = 0; x < texture.cols; ++x) {
      const cv::Vec3b f(table[avg[x][0]][0], table[avg[x][1]][1], table[avg[x][2]][2]);
      const int a = (c[x] * r[x] + 127) / 255;  // 0..255
      if (a == 0) {
        t[x] = f;
        continue;
      }
      for (int k = 0; k < 3; ++k) t[x][k] = static_cast<uint8_t>((f[k] * (255 - a) + t[x][k] * a + 127) / 255);
    }
  }
}

}  // namespace headcast
