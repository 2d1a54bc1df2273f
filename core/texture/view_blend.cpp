#include "core/texture/view_blend.h"

#include <emmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/texture/triangle_spans.h"

namespace headcast {
namespace {

constexpr int kMaxSources = 16;

// A source image as raw pointers: cv::Mat accessors are out-of-line calls, far too slow
// for the innermost loop.
struct RawSource {
  const uint8_t* image = nullptr;
  size_t step = 0;
  int width = 0, height = 0;
  float max_sx = 0, max_sy = 0;
  const float* depth = nullptr;  // null: no visibility test
  size_t depth_step = 0;         // in floats
  const float* weight = nullptr; // null: no per-pixel weight
  size_t weight_step = 0;        // in floats
};

RawSource raw(const BlendSource& s) {
  RawSource r;
  CV_Assert(s.image.type() == CV_8UC3 && s.image.cols >= 2 && s.image.rows >= 2);
  r.image = s.image.ptr<uint8_t>();
  r.step = s.image.step[0];
  r.width = s.image.cols;
  r.height = s.image.rows;
  r.max_sx = r.width - 1.001f;
  r.max_sy = r.height - 1.001f;
  if (!s.depth.empty()) {
    CV_Assert(s.depth.type() == CV_32F && s.depth.size() == s.image.size());
    r.depth = s.depth.ptr<float>();
    r.depth_step = s.depth.step[0] / sizeof(float);
  }
  if (!s.pixel_weight.empty()) {
    CV_Assert(s.pixel_weight.type() == CV_32F && s.pixel_weight.size() == s.image.size());
    r.weight = s.pixel_weight.ptr<float>();
    r.weight_step = s.pixel_weight.step[0] / sizeof(float);
  }
  return r;
}

// Per-span state of one source: homogeneous point and raw weight at the current texel
// and their steps per texel.
struct SpanSource {
  float h0, h1, h2, d0, d1, d2;
  float w, dw;
  const RawSource* src;
};

// Six bytes (two BGR pixels) into the low lanes, without reading past them. Loaded as
// 4 + 2 bytes straight into registers: a memcpy into a 64-bit variable went through the
// stack and stalled on store forwarding.
inline __m128i load_two_pixels(const uint8_t* p) {
  uint32_t lo;
  uint16_t hi;
  std::memcpy(&lo, p, 4);
  std::memcpy(&hi, p + 4, 2);
  return _mm_insert_epi16(_mm_cvtsi32_si128(static_cast<int>(lo)), hi, 2);
}

// Bilinear BGR sample between the pixel at r0, its right neighbour and the two below,
// as floats (B, G, R, 0) times 256. SSE2 (x86-64's baseline) in 16-bit fixed point with
// 1/16 pixel steps: converting twelve bytes to float one by one was the loop's largest
// cost.
inline __m128 bilinear_bgr(const uint8_t* r0, size_t step, float fx, float fy) {
  const int ix = static_cast<int>(fx * 16.f + 0.5f), iy = static_cast<int>(fy * 16.f + 0.5f);
  const int w00 = (16 - ix) * (16 - iy), w01 = ix * (16 - iy), w10 = (16 - ix) * iy, w11 = ix * iy;
  const __m128i zero = _mm_setzero_si128();
  const __m128i top = _mm_unpacklo_epi8(load_two_pixels(r0), zero);
  const __m128i bottom = _mm_unpacklo_epi8(load_two_pixels(r0 + step), zero);
  const __m128i wt = _mm_setr_epi16(w00, w00, w00, w01, w01, w01, 0, 0);
  const __m128i wb = _mm_setr_epi16(w10, w10, w10, w11, w11, w11, 0, 0);
  // 255 * 256 fits an unsigned 16-bit lane: the sums cannot wrap.
  __m128i s = _mm_add_epi16(_mm_mullo_epi16(top, wt), _mm_mullo_epi16(bottom, wb));
  s = _mm_add_epi16(s, _mm_srli_si128(s, 6));  // left pixel + right pixel
  return _mm_cvtepi32_ps(_mm_unpacklo_epi16(s, zero));
}

inline float shape_weight(float r, float floor, float inv_range, int power) {
  float s = (r - floor) * inv_range;
  if (s <= 0.f) return 0.f;
  s = std::min(s, 1.f);
  switch (power) {
    case 2: return s * s;
    case 3: return s * s * s;
    case 4: return (s * s) * (s * s);
    default: return s;
  }
}

template <bool kPerspective>
void blend_impl(const BlendInput& in, cv::Mat& colour, cv::Mat& coverage) {
  const int W = colour.cols, H = colour.rows;
  const float floor = in.weight_floor;
  const float inv_range = 1.f / std::max(1e-6f, 1.f - in.weight_floor);
  const float cover_scale = 255.f / std::max(1e-6f, in.saturation);
  const float tol = in.depth_tolerance, tol_rel = 1.f + in.depth_tolerance_rel;
  const int power = in.weight_power;
  const int sharpness = std::clamp(in.sharpness, 0, 16);
  std::vector<RawSource> sources;
  for (const BlendSource& s : in.images) sources.push_back(raw(s));
  uint8_t* colour_data = colour.ptr<uint8_t>();
  uint8_t* cover_data = coverage.ptr<uint8_t>();
  const size_t colour_step = colour.step[0], cover_step = coverage.step[0];
  SpanSource ss[kMaxSources];
  for (const BlendTriangle& tri : in.triangles) {
    const int n = std::min(tri.num_sources, kMaxSources);
    if (n == 0) continue;
    const TriangleSource* ts = in.sources.data() + tri.first_source;
    for_each_triangle_span(tri.corners, W, H, [&](int y, int x0, int x1) {
      const float xc = x0 + 0.5f, yc = y + 0.5f;
      // The raw weight is affine along the span: a source below the floor at both ends
      // is below it everywhere and drops out of the span.
      int active = 0;
      for (int k = 0; k < n; ++k) {
        const float* wt = ts[k].weight;
        const float w_begin = wt[0] * xc + wt[1] * yc + wt[2];
        const float w_end = w_begin + wt[0] * (x1 - 1 - x0);
        if (w_begin <= floor && w_end <= floor) continue;
        const float* m = ts[k].m;
        ss[active++] = {m[0] * xc + m[1] * yc + m[2], m[3] * xc + m[4] * yc + m[5],
                        m[6] * xc + m[7] * yc + m[8], m[0], m[3], m[6], w_begin, wt[0],
                        &sources[ts[k].source]};
      }
      if (active == 0) return;
      uint8_t* out_c = colour_data + y * colour_step;
      uint8_t* out_w = cover_data + y * cover_step;
      for (int x = x0; x < x1; ++x) {
        float w_seen[kMaxSources];
        __m128 c_seen[kMaxSources];  // B, G, R (x 256), unused
        int seen = 0;
        float w_max = 0.f;
        for (int k = 0; k < active; ++k) {
          SpanSource& s = ss[k];
          const float raw_w = s.w;
          float px = s.h0, py = s.h1;
          const float z = s.h2;
          s.h0 += s.d0;
          s.h1 += s.d1;
          s.h2 += s.d2;
          s.w += s.dw;
          float w = shape_weight(raw_w, floor, inv_range, power);
          if (w <= 0.f) continue;
          const RawSource& src = *s.src;
          if (kPerspective) {
            if (z <= 1e-6f) continue;
            const float iz = 1.f / z;
            px *= iz;
            py *= iz;
          }
          if (!(px >= 0.f && py >= 0.f && px <= src.width && py <= src.height)) continue;
          const int ix = std::min(static_cast<int>(px), src.width - 1);
          const int iy = std::min(static_cast<int>(py), src.height - 1);
          if (kPerspective && src.depth != nullptr && z > src.depth[iy * src.depth_step + ix] * tol_rel + tol)
            continue;  // something nearer covers this pixel: occluded
          if (src.weight != nullptr) {
            w *= src.weight[iy * src.weight_step + ix];
            if (w <= 0.f) continue;
          }
          // Bilinear sample; pixel centres are at +0.5.
          const float sx = std::clamp(px - 0.5f, 0.f, src.max_sx);
          const float sy = std::clamp(py - 0.5f, 0.f, src.max_sy);
          const int bx = static_cast<int>(sx), by = static_cast<int>(sy);
          const uint8_t* r0 = src.image + by * src.step + 3 * bx;
          c_seen[seen] = bilinear_bgr(r0, src.step, sx - bx, sy - by);
          w_seen[seen++] = w;
          w_max = std::max(w_max, w);
        }
        // Texels nobody sees are left alone, so that a neighbouring triangle's hair of
        // overlap along a shared edge cannot erase what it wrote there.
        if (seen > 0) {
          // Sharpening: each weight scaled by (w / w_max)^sharpness, so that with
          // sharpness > 0 views mix only where they are about equally good.
          const float inv_max = 1.f / w_max;
          float sum_w = 0.f;
          __m128 acc = _mm_setzero_ps();
          for (int k = 0; k < seen; ++k) {
            float b = w_seen[k];
            const float rel = w_seen[k] * inv_max;
            for (int p = 0; p < sharpness; ++p) b *= rel;
            acc = _mm_add_ps(acc, _mm_mul_ps(_mm_set1_ps(b), c_seen[k]));
            sum_w += b;
          }
          out_w[x] = static_cast<uint8_t>(std::clamp(w_max * cover_scale + 0.5f, 1.f, 255.f));
          alignas(16) float bgr[4];
          _mm_store_ps(bgr, _mm_mul_ps(acc, _mm_set1_ps(1.f / (256.f * sum_w))));
          uint8_t* c = out_c + 3 * x;
          for (int ch = 0; ch < 3; ++ch) c[ch] = static_cast<uint8_t>(std::min(255.f, bgr[ch] + 0.5f));
        }
      }
    });
  }
}

}  // namespace

bool barycentric_matrix(const cv::Point2f q[3], float b[9]) {
  const cv::Point2f e1 = q[1] - q[0], e2 = q[2] - q[0];
  const float det = e1.cross(e2);
  if (std::abs(det) < 1e-9f) return false;
  const float inv = 1.f / det;
  // b1 = (p - q0) x e2 / det, b2 = e1 x (p - q0) / det, b0 = 1 - b1 - b2.
  const float b1[3] = {e2.y * inv, -e2.x * inv, (q[0].y * e2.x - q[0].x * e2.y) * inv};
  const float b2[3] = {-e1.y * inv, e1.x * inv, (q[0].x * e1.y - q[0].y * e1.x) * inv};
  for (int c = 0; c < 3; ++c) {
    b[3 + c] = b1[c];
    b[6 + c] = b2[c];
    b[c] = (c == 2 ? 1.f : 0.f) - b1[c] - b2[c];
  }
  return true;
}

void plane_through(const float bary[9], const float v[3], float out[3]) {
  for (int c = 0; c < 3; ++c) out[c] = v[0] * bary[c] + v[1] * bary[3 + c] + v[2] * bary[6 + c];
}

void blend_views(const BlendInput& input, bool perspective, cv::Mat& colour, cv::Mat& coverage) {
  CV_Assert(colour.type() == CV_8UC3 && coverage.type() == CV_8U && colour.size() == coverage.size());
  if (perspective)
    blend_impl<true>(input, colour, coverage);
  else
    blend_impl<false>(input, colour, coverage);
}

}  // namespace headcast
