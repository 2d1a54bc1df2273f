#include "core/texture/texture_compose.h"

#include <emmintrin.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "core/texture/large_buffers.h"

namespace headcast {

cv::Mat coarse_feather(const cv::Mat& coverage, const cv::Mat& ignore, float feather_px, int downscale,
                       cv::Mat& scratch, const cv::Mat& outside, float inner_feather_px) {
  CV_Assert(coverage.type() == CV_8U && downscale >= 1);
  CV_Assert(ignore.empty() || (ignore.type() == CV_8U && ignore.size() == coverage.size()));
  CV_Assert(outside.empty() || outside.type() == CV_8U);
  const cv::Size small((coverage.cols + downscale - 1) / downscale, (coverage.rows + downscale - 1) / downscale);
  create_large(scratch, coverage.rows, coverage.cols, CV_8U);
  cv::Mat& ok = scratch;
  cv::compare(coverage, 0, ok, cv::CMP_GT);
  if (!ignore.empty()) cv::bitwise_or(ok, ignore, ok);
  // An 8-bit area average is exactly 255 only where every texel of the cell is.
  cv::Mat cells;
  cv::resize(ok, cells, small, 0, 0, cv::INTER_AREA);
  const cv::Mat good = cells >= 255;
  // Minus one cell: a cell next to a partly covered one is 0 too, so the bilinear
  // scale-up never lifts a texel of an uncovered cell above zero.
  auto ramp_of = [&](const cv::Mat& not_gap, float px) {
    cv::Mat dist;
    cv::distanceTransform(not_gap, dist, cv::DIST_L2, 3);
    cv::Mat ramp = (dist - 1.0) * (downscale / std::max(1.f, px));
    cv::min(cv::max(ramp, 0.0), 1.0, ramp);
    return ramp;
  };
  if (outside.empty() || inner_feather_px >= feather_px) return ramp_of(good, feather_px);
  // Gaps enclosed by covered texels (folds the views do not see into: the lid and lip
  // rims, the nostrils, under the jaw) take the narrower band: what surrounds them is
  // seen well, and a wide band there only puts the average's colour over lids and lips.
  // Gaps that reach the head border (past the side views' silhouettes) keep the wide one.
  cv::Mat border;
  cv::resize(outside, border, small, 0, 0, cv::INTER_AREA);
  border = border > 0;
  cv::dilate(border, border, cv::Mat());
  cv::Mat labels;
  const int n = cv::connectedComponents(~good, labels, 8, CV_32S);
  std::vector<uint8_t> reaches(n, 0);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const uint8_t* b = border.ptr<uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x)
      if (l[x] > 0 && (b[x] || x == 0 || y == 0 || x == labels.cols - 1 || y == labels.rows - 1))
        reaches[l[x]] = 1;
  }
  cv::Mat not_outer = good.clone(), not_inner = good.clone();
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    uint8_t* o = not_outer.ptr<uint8_t>(y);
    uint8_t* i = not_inner.ptr<uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x)
      if (l[x] > 0) (reaches[l[x]] ? i[x] : o[x]) = 255;
  }
  return cv::min(ramp_of(not_outer, feather_px), ramp_of(not_inner, inner_feather_px));
}

void blend_alpha(const cv::Mat& coverage, const cv::Mat& coarse_ramp, cv::Mat& alpha) {
  CV_Assert(coverage.type() == CV_8U);
  // The ramp goes up as 8 bits (bilinear resize of 8-bit images is the fast path).
  cv::Mat ramp8;
  coarse_ramp.convertTo(ramp8, CV_8U, 255.0);
  create_large(alpha, coverage.rows, coverage.cols, CV_8U);
  cv::resize(ramp8, alpha, coverage.size(), 0, 0, cv::INTER_LINEAR);
  cv::multiply(alpha, coverage, alpha, 1.0 / 255);
}

void compose_texture(cv::Mat& texture, const cv::Mat& alpha_mat, const cv::Mat& average, const ToneShift& tone) {
  CV_Assert(texture.type() == CV_8UC3 && average.type() == CV_8UC3 && alpha_mat.type() == CV_8U);
  CV_Assert(texture.size() == alpha_mat.size() && texture.size() == average.size());
  // Per row: each texel's alpha repeated for its three bytes, then one flat pass over
  // the bytes, eight at a time in 16-bit lanes (SSE2). Per-texel code with table lookups
  // cost 16 ms per 2048 x 2048 texture, this ~3.
  const int n = 3 * texture.cols;
  std::vector<uint16_t> gain(n + 8), alpha(n + 8);
  for (int i = 0; i < n; ++i) gain[i] = tone.gain[i % 3];
  const __m128i zero = _mm_setzero_si128(), low_byte = _mm_set1_epi16(0xFF), c255 = _mm_set1_epi16(255);
  const __m128i c128 = _mm_set1_epi16(128);
  for (int y = 0; y < texture.rows; ++y) {
    uint8_t* t = texture.ptr<uint8_t>(y);
    const uint8_t* avg = average.ptr<uint8_t>(y);
    const uint8_t* am = alpha_mat.ptr<uint8_t>(y);
    for (int x = 0; x < texture.cols; ++x) alpha[3 * x] = alpha[3 * x + 1] = alpha[3 * x + 2] = am[x];
    int i = 0;
    for (; i + 8 <= n; i += 8) {
      const __m128i v = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(avg + i)), zero);
      const __m128i g = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&gain[i]));
      // f = min(255, (v * g) >> 8): v * g < 255 * 2^16, so the high half is < 255 and
      // any non-zero high half means "saturate".
      const __m128i lo = _mm_mullo_epi16(v, g), hi = _mm_mulhi_epu16(v, g);
      const __m128i f = _mm_or_si128(_mm_srli_epi16(lo, 8), _mm_and_si128(_mm_cmpgt_epi16(hi, zero), low_byte));
      const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&alpha[i]));
      const __m128i tv = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(t + i)), zero);
      // (f (255 - a) + t a) / 255, rounded: x + 128 + ((x + 128) >> 8), >> 8. Fits 16 bits.
      __m128i s = _mm_add_epi16(_mm_add_epi16(_mm_mullo_epi16(f, _mm_sub_epi16(c255, a)), _mm_mullo_epi16(tv, a)), c128);
      s = _mm_srli_epi16(_mm_add_epi16(s, _mm_srli_epi16(s, 8)), 8);
      _mm_storel_epi64(reinterpret_cast<__m128i*>(t + i), _mm_packus_epi16(s, zero));
    }
    for (; i < n; ++i) {
      const uint32_t f = tone.apply(avg[i], i % 3), a = alpha[i];
      const uint32_t s = f * (255u - a) + t[i] * a + 128u;
      t[i] = static_cast<uint8_t>((s + (s >> 8)) >> 8);
    }
  }
}

}  // namespace headcast
