#include "core/texture/view_blend.h"

#include <emmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/texture/large_buffers.h"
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
  float fwidth = 0, fheight = 0;  // as floats, for the bounds test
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
  r.fwidth = static_cast<float>(r.width);
  r.fheight = static_cast<float>(r.height);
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
// cost. Horizontal weights go in by shuffles (lanes a a a b b b 0 0), not eight inserts.
inline __m128 bilinear_bgr(const uint8_t* r0, size_t step, float fx, float fy) {
  const int ix = static_cast<int>(fx * 16.f + 0.5f), iy = static_cast<int>(fy * 16.f + 0.5f);
  const __m128i zero = _mm_setzero_si128();
  const __m128i ab = _mm_cvtsi32_si128(((ix & 0xFFFF) << 16) | (16 - ix));  // lanes: 16 - ix, ix, 0, 0
  const __m128i wx = _mm_unpacklo_epi64(_mm_shufflelo_epi16(ab, _MM_SHUFFLE(1, 0, 0, 0)),
                                        _mm_shufflelo_epi16(ab, _MM_SHUFFLE(2, 2, 1, 1)));
  __m128i top = _mm_mullo_epi16(_mm_unpacklo_epi8(load_two_pixels(r0), zero), wx);
  __m128i bottom = _mm_mullo_epi16(_mm_unpacklo_epi8(load_two_pixels(r0 + step), zero), wx);
  top = _mm_add_epi16(top, _mm_srli_si128(top, 6));  // left + right: <= 255 * 16
  bottom = _mm_add_epi16(bottom, _mm_srli_si128(bottom, 6));
  // Then vertically; 255 * 256 fits an unsigned 16-bit lane.
  const __m128i s = _mm_add_epi16(_mm_mullo_epi16(top, _mm_set1_epi16(static_cast<short>(16 - iy))),
                                  _mm_mullo_epi16(bottom, _mm_set1_epi16(static_cast<short>(iy))));
  return _mm_cvtepi32_ps(_mm_unpacklo_epi16(s, zero));
}

template <int kPower>
inline float shape_weight(float r, float floor, float inv_range) {
  float s = std::min((r - floor) * inv_range, 1.f);
  if (s <= 0.f) return 0.f;
  float out = s;
  for (int p = 1; p < kPower; ++p) out *= s;
  return out;
}

struct KernelConstants {
  float floor, inv_range, tol, tol_rel;
  int power;
};

// One source along one span: the weight of every texel (0: not seen) and, where it is
// positive, the sampled colour. A loop of its own per source keeps the running
// homogeneous point in registers; interleaving the sources per texel kept it in memory
// and was 1.4x slower.
template <bool kPerspective, int kPower>
void sample_span(SpanSource s, int len, const KernelConstants& k, float* w_out, __m128* c_out) {
  const RawSource& src = *s.src;
  for (int i = 0; i < len; ++i, s.h0 += s.d0, s.h1 += s.d1, s.h2 += s.d2, s.w += s.dw) {
    w_out[i] = 0.f;
    float w = shape_weight<kPower>(s.w, k.floor, k.inv_range);
    if (w <= 0.f) continue;
    float px = s.h0, py = s.h1;
    const float z = s.h2;
    if (kPerspective) {
      if (z <= 1e-6f) continue;
      const float iz = 1.f / z;
      px *= iz;
      py *= iz;
    }
    if (!(px >= 0.f && py >= 0.f && px <= src.fwidth && py <= src.fheight)) continue;
    const int ix = std::min(static_cast<int>(px), src.width - 1);
    const int iy = std::min(static_cast<int>(py), src.height - 1);
    if (kPerspective && src.depth != nullptr && z > src.depth[iy * src.depth_step + ix] * k.tol_rel + k.tol)
      continue;  // something nearer covers this pixel: occluded
    if (src.weight != nullptr) {
      w *= src.weight[iy * src.weight_step + ix];
      if (w <= 0.f) continue;
    }
    // Bilinear sample; pixel centres are at +0.5.
    const float sx = std::clamp(px - 0.5f, 0.f, src.max_sx);
    const float sy = std::clamp(py - 0.5f, 0.f, src.max_sy);
    const int bx = static_cast<int>(sx), by = static_cast<int>(sy);
    c_out[i] = bilinear_bgr(src.image + by * src.step + 3 * bx, src.step, sx - bx, sy - by);
    w_out[i] = w;
  }
}

template <bool kPerspective>
void sample_span_any(const SpanSource& s, int len, const KernelConstants& k, float* w_out, __m128* c_out) {
  switch (k.power) {  // the power as a template argument: no switch per texel
    case 2: return sample_span<kPerspective, 2>(s, len, k, w_out, c_out);
    case 3: return sample_span<kPerspective, 3>(s, len, k, w_out, c_out);
    case 4: return sample_span<kPerspective, 4>(s, len, k, w_out, c_out);
    default: return sample_span<kPerspective, 1>(s, len, k, w_out, c_out);
  }
}

template <bool kPerspective>
void blend_impl(const BlendInput& in, cv::Mat& colour, cv::Mat& coverage) {
  const int W = colour.cols, H = colour.rows;
  KernelConstants kc;
  kc.floor = in.weight_floor;
  kc.inv_range = 1.f / std::max(1e-6f, 1.f - in.weight_floor);
  kc.tol = in.depth_tolerance;
  kc.tol_rel = 1.f + in.depth_tolerance_rel;
  kc.power = std::clamp(in.weight_power, 1, 4);
  const float cover_scale = 255.f / std::max(1e-6f, in.saturation);
  const int sharpness = std::clamp(in.sharpness, 0, 16);
  std::vector<RawSource> sources;
  for (const BlendSource& s : in.images) sources.push_back(raw(s));
  uint8_t* colour_data = colour.ptr<uint8_t>();
  uint8_t* cover_data = coverage.ptr<uint8_t>();
  const size_t colour_step = colour.step[0], cover_step = coverage.step[0];
  // Per-span results of each source: weights and colours (B, G, R x 256, unused).
  std::vector<float> w_buf(static_cast<size_t>(kMaxSources) * W);
  struct alignas(16) Bgr {
    float v[4];
  };
  std::vector<Bgr> c_store(static_cast<size_t>(kMaxSources) * W);
  __m128* c_buf = reinterpret_cast<__m128*>(c_store.data());
  SpanSource ss[kMaxSources];
  for (const BlendTriangle& tri : in.triangles) {
    const int n = std::min(tri.num_sources, kMaxSources);
    if (n == 0) continue;
    const TriangleSource* ts = in.sources.data() + tri.first_source;
    for_each_triangle_span(tri.corners, W, H, [&](int y, int x0, int x1) {
      const float xc = x0 + 0.5f, yc = y + 0.5f;
      const int len = x1 - x0;
      // The raw weight is affine along the span: a source below the floor at both ends
      // is below it everywhere and drops out of the span.
      int active = 0;
      for (int k = 0; k < n; ++k) {
        const float* wt = ts[k].weight;
        const float w_begin = wt[0] * xc + wt[1] * yc + wt[2];
        const float w_end = w_begin + wt[0] * (len - 1);
        if (w_begin <= kc.floor && w_end <= kc.floor) continue;
        const float* m = ts[k].m;
        ss[active] = {m[0] * xc + m[1] * yc + m[2], m[3] * xc + m[4] * yc + m[5],
                      m[6] * xc + m[7] * yc + m[8], m[0], m[3], m[6], w_begin, wt[0],
                      &sources[ts[k].source]};
        sample_span_any<kPerspective>(ss[active], len, kc, &w_buf[active * W], &c_buf[active * W]);
        ++active;
      }
      if (active == 0) return;
      uint8_t* out_c = colour_data + y * colour_step + 3 * x0;
      uint8_t* out_w = cover_data + y * cover_step + x0;
      for (int i = 0; i < len; ++i) {
        float w_max = 0.f;
        for (int k = 0; k < active; ++k) w_max = std::max(w_max, w_buf[k * W + i]);
        // Texels nobody sees are left alone, so that a neighbouring triangle's hair of
        // overlap along a shared edge cannot erase what it wrote there.
        if (w_max <= 0.f) continue;
        // Sharpening: each weight scaled by (w / w_max)^sharpness, so that with
        // sharpness > 0 views mix only where they are about equally good.
        const float inv_max = 1.f / w_max;
        float sum_w = 0.f;
        __m128 acc = _mm_setzero_ps();
        for (int k = 0; k < active; ++k) {
          const float wk = w_buf[k * W + i];
          if (wk <= 0.f) continue;
          float b = wk;
          const float rel = wk * inv_max;
          for (int p = 0; p < sharpness; ++p) b *= rel;
          acc = _mm_add_ps(acc, _mm_mul_ps(_mm_set1_ps(b), c_buf[k * W + i]));
          sum_w += b;
        }
        out_w[i] = static_cast<uint8_t>(std::clamp(w_max * cover_scale + 0.5f, 1.f, 255.f));
        // Round, saturate to bytes and store the three of them.
        const __m128i v = _mm_cvtps_epi32(_mm_mul_ps(acc, _mm_set1_ps(1.f / (256.f * sum_w))));
        const __m128i bytes = _mm_packus_epi16(_mm_packs_epi32(v, v), v);
        const uint32_t bgr = static_cast<uint32_t>(_mm_cvtsi128_si32(bytes));
        std::memcpy(out_c + 3 * i, &bgr, 3);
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

void blend_views_into_new(const BlendInput& input, bool perspective, int size, cv::Mat& colour, cv::Mat& coverage) {
  create_large(colour, size, size, CV_8UC3);
  create_large(coverage, size, size, CV_8U);
  coverage.setTo(0);
  blend_views(input, perspective, colour, coverage);
}

}  // namespace headcast
