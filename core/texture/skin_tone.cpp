#include "core/texture/skin_tone.h"

#include <emmintrin.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"

namespace headcast {
namespace {

std::vector<cv::Point> polygon(const Landmarks2d& lm, int first, int last) {
  std::vector<cv::Point> out;
  for (int i = first; i <= last; ++i)
    out.push_back(cv::Point(cvRound(lm[i].x * 16), cvRound(lm[i].y * 16)));
  return out;
}

}  // namespace

cv::Mat face_skin_mask(cv::Size size, const Landmarks2d& lm) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  std::vector<cv::Point> all = polygon(lm, 0, 67), hull;
  cv::convexHull(all, hull);
  const int shift = 4;
  cv::fillConvexPoly(mask, hull, cv::Scalar(255), cv::LINE_8, shift);
  // Margins scale with the inter-ocular distance (outer eye corners 37 and 46).
  const double iod = cv::norm(lm[36] - lm[45]);
  const auto cut = [&](const std::vector<cv::Point>& p, bool closed, double grow) {
    if (closed)
      cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{p}, cv::Scalar(0), cv::LINE_8, shift);
    cv::polylines(mask, std::vector<std::vector<cv::Point>>{p}, closed, cv::Scalar(0),
                  std::max(1, cvRound(grow * iod)), cv::LINE_8, shift);
  };
  cut(polygon(lm, 36, 41), true, 0.12);  // eyes: lids and lashes too
  cut(polygon(lm, 42, 47), true, 0.12);
  cut(polygon(lm, 17, 21), false, 0.10);  // brows: hair, not skin
  cut(polygon(lm, 22, 26), false, 0.10);
  cut(polygon(lm, 48, 59), true, 0.06);   // mouth: lips, teeth
  cut(polygon(lm, 31, 35), false, 0.06);  // nostrils: shadowed
  return mask;
}

cv::Vec3b median_bgr(const cv::Mat& bgr, const cv::Mat& mask, int min_pixels) {
  if (bgr.type() != CV_8UC3 || mask.type() != CV_8U || bgr.size() != mask.size())
    throw Error("texture: the skin colour needs an 8-bit BGR image and a mask of its size");
  int hist[3][256] = {};
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* p = bgr.ptr<cv::Vec3b>(y);
    const uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      if (m[x] == 0) continue;
      ++n;
      for (int c = 0; c < 3; ++c) ++hist[c][p[x][c]];
    }
  }
  if (n < min_pixels)
    throw Error("texture: the face shows too little skin (" + std::to_string(n) +
                " pixels) to measure its colour");
  cv::Vec3b out;
  for (int c = 0; c < 3; ++c) {
    int acc = 0, v = 0;
    while (acc + hist[c][v] < (n + 1) / 2) acc += hist[c][v++];  // the lower median
    out[c] = static_cast<uint8_t>(v);
  }
  return out;
}

ToneShift tone_shift(const cv::Vec3b& from, const cv::Vec3b& to) {
  ToneShift t;
  for (int c = 0; c < 3; ++c)
    t.gain[c] = static_cast<uint16_t>(
        std::min(65535.0, std::ceil(256.0 * to[c] / std::max<int>(from[c], 1))));
  return t;
}

void ToneShift::apply(const cv::Mat& bgr, cv::Mat& out) const {
  CV_Assert(bgr.type() == CV_8UC3);
  out.create(bgr.size(), CV_8UC3);
  // 16 pixels (48 bytes, where the channels' period of 3 meets the registers' 16) at a
  // time: v * gain >> 8 is the high half of (v << 8) * gain, saturated to 255 before the
  // pack (which saturates signed). The scalar apply() per byte does the rest of a row and
  // is the reference the test holds this to.
  __m128i g[6];
  for (int h = 0; h < 6; ++h) {
    alignas(16) uint16_t lanes[8];
    for (int j = 0; j < 8; ++j) lanes[j] = gain[(8 * h + j) % 3];
    g[h] = _mm_load_si128(reinterpret_cast<const __m128i*>(lanes));
  }
  const __m128i zero = _mm_setzero_si128(), top = _mm_set1_epi16(255);
  auto scaled = [&](__m128i v16, const __m128i& gain16) {
    const __m128i x = _mm_mulhi_epu16(_mm_slli_epi16(v16, 8), gain16);
    return _mm_subs_epu16(x, _mm_subs_epu16(x, top));  // min(x, 255)
  };
  const int bytes = 3 * bgr.cols;
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* s = bgr.ptr<uint8_t>(y);
    uint8_t* d = out.ptr<uint8_t>(y);
    int i = 0;
    for (; i + 48 <= bytes; i += 48)
      for (int c = 0; c < 3; ++c) {
        const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i + 16 * c));
        const __m128i lo = scaled(_mm_unpacklo_epi8(v, zero), g[2 * c]);
        const __m128i hi = scaled(_mm_unpackhi_epi8(v, zero), g[2 * c + 1]);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(d + i + 16 * c), _mm_packus_epi16(lo, hi));
      }
    for (; i < bytes; ++i) d[i] = apply(s[i], i % 3);
  }
}

}  // namespace headcast
