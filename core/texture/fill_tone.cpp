#include "core/texture/fill_tone.h"

#include <emmintrin.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"

namespace headcast {
namespace {

// Values (CV_32FC3) known where weight (CV_32F, 0..1) is 1, smoothly filled elsewhere:
// pull the weighted values down a pyramid to 1x1, then push the coarser level's estimate
// back up into the cells each level does not know (Gortler et al.'s push-pull).
cv::Mat push_pull(const cv::Mat& values, const cv::Mat& weight, int relax) {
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
  cv::Mat filled = push_pull(coarse_values, cv::min(coarse_w * 4.0f, 1.0f), relax);
  cv::Mat up;
  cv::resize(filled, up, values.size(), 0, 0, cv::INTER_LINEAR);
  const cv::Mat known = values.mul(w3), unknown = cv::Scalar::all(1) - w3;
  cv::Mat out = known + up.mul(unknown);
  // Relaxation towards the membrane (Laplace) solution at this level: each unknown cell
  // takes its four neighbours' mean. The coarse estimate alone is a wide average, which
  // next to the known cells differs from them (a step at the photo's edge); a few Jacobi
  // sweeps per level, coarse to fine, is a multigrid cycle and removes it.
  static const cv::Mat kNeighbours =
      (cv::Mat_<float>(3, 3) << 0, 0.25f, 0, 0.25f, 0, 0.25f, 0, 0.25f, 0);
  cv::Mat mean;
  for (int i = 0; i < relax; ++i) {
    cv::filter2D(out, mean, -1, kNeighbours, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    out = known + mean.mul(unknown);
  }
  return out;
}

// Each unknown cell (known == 0) takes the value of the known cell nearest to it, softened
// by a Gaussian of blur_cells: the colour right beyond the photo's edge, on either side of
// a gap (the upper lid's above, the lower lid's below), where a membrane would already
// be their mean.
cv::Mat nearest_known(const cv::Mat& values, const cv::Mat& known, double blur_cells) {
  cv::Mat dist, labels;
  cv::distanceTransform(~known, dist, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  std::vector<cv::Vec3f> at(1, cv::Vec3f(0, 0, 0));  // label -> the known cell's value
  for (int y = 0; y < labels.rows; ++y) {
    const uint8_t* k = known.ptr<uint8_t>(y);
    const int* l = labels.ptr<int>(y);
    const cv::Vec3f* v = values.ptr<cv::Vec3f>(y);
    for (int x = 0; x < labels.cols; ++x)
      if (k[x]) {
        if (static_cast<int>(at.size()) <= l[x]) at.resize(l[x] + 1, cv::Vec3f(0, 0, 0));
        at[l[x]] = v[x];
      }
  }
  cv::Mat out(values.size(), CV_32FC3);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    cv::Vec3f* o = out.ptr<cv::Vec3f>(y);
    for (int x = 0; x < labels.cols; ++x)
      o[x] = l[x] > 0 && l[x] < static_cast<int>(at.size()) ? at[l[x]] : cv::Vec3f(0, 0, 0);
  }
  if (blur_cells > 0) cv::GaussianBlur(out, out, cv::Size(), blur_cells);
  return out;
}

cv::Mat gaussian_of(const cv::Mat& dist, double sigma) {
  cv::Mat g;
  cv::exp(dist.mul(dist) * (-0.5 / (sigma * sigma)), g);
  return g;
}

// a * w + b * (1 - w), w CV_32F, a and b CV_32FC3.
cv::Mat mix(const cv::Mat& a, const cv::Mat& b, const cv::Mat& w) {
  cv::Mat w3;
  cv::merge(std::vector<cv::Mat>{w, w, w}, w3);
  return a.mul(w3) + b.mul(cv::Scalar::all(1) - w3);
}

}  // namespace

void cell_means(const cv::Mat& photo, const cv::Mat& alpha, const cv::Mat& fill, cv::Size grid,
                cv::Mat& photo_lo, cv::Mat& used_lo, cv::Mat& fill_lo) {
  const int kx = photo.cols / grid.width, ky = photo.rows / grid.height;
  if (kx * grid.width != photo.cols || ky * grid.height != photo.rows || kx < 1 || ky < 1) {
    const cv::Mat used = alpha >= 253;
    cv::Mat photo_only(photo.size(), CV_8UC3, cv::Scalar::all(0));
    photo.copyTo(photo_only, used);
    cv::resize(photo_only, photo_lo, grid, 0, 0, cv::INTER_AREA);
    cv::resize(used, used_lo, grid, 0, 0, cv::INTER_AREA);
    cv::resize(fill, fill_lo, grid, 0, 0, cv::INTER_AREA);
    return;
  }
  photo_lo.create(grid, CV_8UC3);
  used_lo.create(grid, CV_8U);
  fill_lo.create(grid, CV_8UC3);
  const float inv_area = 1.f / static_cast<float>(kx * ky);
  // Down the cell's rows first, into one sum per texel and channel (contiguous: the compiler
  // vectorises it), then across each cell. 16 bits hold up to 257 rows of 255.
  const int n = 3 * photo.cols;
  std::vector<uint16_t> ps(n), fs(n), us(photo.cols);
  std::vector<uint8_t> keep(n);
  for (int gy = 0; gy < grid.height; ++gy) {
    std::vector<int> cp(3 * grid.width, 0), cf(3 * grid.width, 0), cu(grid.width, 0);
    for (int y0 = gy * ky; y0 < (gy + 1) * ky; y0 += 257) {
      std::fill(ps.begin(), ps.end(), 0);
      std::fill(fs.begin(), fs.end(), 0);
      std::fill(us.begin(), us.end(), 0);
      for (int y = y0; y < std::min((gy + 1) * ky, y0 + 257); ++y) {
        const uint8_t* p = photo.ptr<uint8_t>(y);
        const uint8_t* a = alpha.ptr<uint8_t>(y);
        const uint8_t* f = fill.ptr<uint8_t>(y);
        for (int x = 0; x < photo.cols; ++x) {
          const uint8_t m = a[x] >= 253 ? 0xFF : 0;
          us[x] += m & 1;
          keep[3 * x] = keep[3 * x + 1] = keep[3 * x + 2] = m;
        }
        for (int i = 0; i < n; ++i) {
          ps[i] += p[i] & keep[i];
          fs[i] += f[i];
        }
      }
      for (int gx = 0; gx < grid.width; ++gx)
        for (int x = gx * kx; x < (gx + 1) * kx; ++x) {
          cu[gx] += us[x];
          for (int c = 0; c < 3; ++c) {
            cp[3 * gx + c] += ps[3 * x + c];
            cf[3 * gx + c] += fs[3 * x + c];
          }
        }
    }
    // cv::resize's INTER_AREA at an integer ratio: the cell's sum times 1 / area, rounded
    // to nearest even (saturate_cast of a float).
    uint8_t* po = photo_lo.ptr<uint8_t>(gy);
    uint8_t* uo = used_lo.ptr<uint8_t>(gy);
    uint8_t* fo = fill_lo.ptr<uint8_t>(gy);
    for (int gx = 0; gx < grid.width; ++gx) {
      uo[gx] = cv::saturate_cast<uint8_t>(static_cast<float>(255 * cu[gx]) * inv_area);
      for (int c = 0; c < 3; ++c) {
        po[3 * gx + c] = cv::saturate_cast<uint8_t>(static_cast<float>(cp[3 * gx + c]) * inv_area);
        fo[3 * gx + c] = cv::saturate_cast<uint8_t>(static_cast<float>(cf[3 * gx + c]) * inv_area);
      }
    }
  }
}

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
  cv::Mat photo_lo, weight_lo, fill_lo;
  cell_means(face_bgr, alpha, fill_out, grid, photo_lo, weight_lo, fill_lo);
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
  diff_lo = push_pull(diff_lo, m, p.relax);
  cv::Mat not_photo = ~cells, dist;
  cv::distanceTransform(not_photo, dist, cv::DIST_L2, 3);
  if (p.colour_reach > 0) {
    // Next to the photo part the fill continues the photo's colour itself rather than
    // its difference from the average: in the narrow gaps that no view sees into (the lid
    // and lip rims, the nostrils) the average's own low-frequency features (its lips, its
    // lash line) are wrong for this person, and the photo on either side is the best
    // guess. Right at the edge that colour is the nearest photo cell's; deeper in, the
    // membrane's. The average keeps its finer detail (pores) everywhere.
    std::vector<cv::Mat> colour_c(3);
    for (int c = 0; c < 3; ++c) colour_c[c] = (photo_c[c] / safe_w).mul(m);
    cv::Mat colour_lo;
    cv::merge(colour_c, colour_lo);
    const cv::Mat membrane = push_pull(colour_lo, m, p.relax);
    const cv::Mat nearest = nearest_known(colour_lo, cells, 1.0);
    const cv::Mat edge = gaussian_of(dist, std::max(1e-3, double(p.edge_reach) * n));
    cv::Mat colour = mix(nearest, membrane, edge);
    colour = mix(colour_lo, colour, m);  // exact on the photo cells
    diff_lo = mix(colour - fill_lo, diff_lo,
                  gaussian_of(dist, std::max(1e-3, double(p.colour_reach) * n)));
  }
  // Fading with the distance to the photo part (Gaussian of sigma) and at the head border.
  cv::Mat fade = gaussian_of(dist, std::max(1e-3, double(p.sigma) * n));
  cv::Mat ramp;
  cv::resize(border_ramp, ramp, grid, 0, 0, cv::INTER_LINEAR);
  fade = fade.mul(ramp);
  cv::Mat fade3;
  cv::merge(std::vector<cv::Mat>{fade, fade, fade}, fade3);
  diff_lo = diff_lo.mul(fade3);
  diff_lo.convertTo(diff_lo, CV_16SC3);
  add_upsampled(diff_lo, fill_out);
}

void add_upsampled(const cv::Mat& low, cv::Mat& image) {
  if (low.type() != CV_16SC3 || image.type() != CV_8UC3 || low.empty() || image.empty())
    throw Error("fill tone: add_upsampled needs a CV_16SC3 grid and a CV_8UC3 image");
  const int W = image.cols, H = image.rows, w = low.cols, h = low.rows;
  // cv::resize's INTER_LINEAR sampling: pixel centres, clamped at the border.
  auto taps = [](int out, int in, std::vector<int>& i0, std::vector<float>& f) {
    i0.resize(out);
    f.resize(out);
    const double scale = double(in) / out;
    for (int x = 0; x < out; ++x) {
      double s = (x + 0.5) * scale - 0.5;
      int k = static_cast<int>(std::floor(s));
      double t = s - k;
      if (k < 0) k = 0, t = 0;
      if (k >= in - 1) k = in - 1, t = 0;
      i0[x] = k;
      f[x] = static_cast<float>(t);
    }
  };
  std::vector<int> x0, y0;
  std::vector<float> fx, fy;
  taps(W, w, x0, fx);
  taps(H, h, y0, fy);
  // The grid's rows upsampled across once (w -> W), then each image row is a blend of two
  // of them: contiguous, so the compiler vectorises it.
  cv::Mat across(h, 3 * W, CV_32F);
  for (int r = 0; r < h; ++r) {
    const int16_t* src = low.ptr<int16_t>(r);
    float* dst = across.ptr<float>(r);
    for (int x = 0; x < W; ++x) {
      const int a = 3 * x0[x], b = 3 * std::min(x0[x] + 1, w - 1);
      for (int c = 0; c < 3; ++c)
        dst[3 * x + c] = src[a + c] + fx[x] * static_cast<float>(src[b + c] - src[a + c]);
    }
  }
  for (int y = 0; y < H; ++y) {
    const float* r0 = across.ptr<float>(y0[y]);
    const float* r1 = across.ptr<float>(std::min(y0[y] + 1, h - 1));
    const float t = fy[y];
    uint8_t* out = image.ptr<uint8_t>(y);
    const int n = 3 * W;
    int i = 0;
    // 16 bytes at a time (SSE2): widened to floats, the blend added, rounded to nearest
    // (as cv::resize rounds), saturated by the packs.
    const __m128 tv = _mm_set1_ps(t);
    const __m128i zero = _mm_setzero_si128();
    for (; i + 16 <= n; i += 16) {
      const __m128i bytes = _mm_loadu_si128(reinterpret_cast<const __m128i*>(out + i));
      const __m128i lo16 = _mm_unpacklo_epi8(bytes, zero), hi16 = _mm_unpackhi_epi8(bytes, zero);
      const __m128i w[4] = {_mm_unpacklo_epi16(lo16, zero), _mm_unpackhi_epi16(lo16, zero),
                            _mm_unpacklo_epi16(hi16, zero), _mm_unpackhi_epi16(hi16, zero)};
      __m128i r[4];
      for (int q = 0; q < 4; ++q) {
        const __m128 a = _mm_loadu_ps(r0 + i + 4 * q), b = _mm_loadu_ps(r1 + i + 4 * q);
        const __m128 v =
            _mm_add_ps(_mm_cvtepi32_ps(w[q]), _mm_add_ps(a, _mm_mul_ps(tv, _mm_sub_ps(b, a))));
        r[q] = _mm_cvtps_epi32(v);
      }
      const __m128i packed =
          _mm_packus_epi16(_mm_packs_epi32(r[0], r[1]), _mm_packs_epi32(r[2], r[3]));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), packed);
    }
    for (; i < n; ++i) {
      const float v = out[i] + r0[i] + t * (r1[i] - r0[i]);
      out[i] = static_cast<uint8_t>(std::min(255.f, std::max(0.f, std::nearbyint(v))));
    }
  }
}

}  // namespace headcast
