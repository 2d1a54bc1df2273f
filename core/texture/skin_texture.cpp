#include "core/texture/skin_texture.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "core/model/face_model.h"
#include "core/texture/triangle_spans.h"

namespace headcast {
namespace {

cv::Vec3f unit(const cv::Vec3b& c) { return cv::Vec3f(c[0], c[1], c[2]) / 255.f; }

// Feature masks are drawn on a coarser grid and scaled up: they are soft anyway, and
// blurring at 512 instead of 2048 is 16 times cheaper.
struct FeatureCanvas {
  int size;
  float scale;  // feature grid texels per layout texel
  explicit FeatureCanvas(int layout_size)
      : size(std::min(layout_size, 512)), scale(static_cast<float>(size) / layout_size) {}
  cv::Mat blank() const { return cv::Mat::zeros(size, size, CV_32F); }
  cv::Point at(const cv::Point2f& texel) const {  // 4 fractional bits for cv drawing
    return cv::Point(cvRound(texel.x * scale * 16), cvRound(texel.y * scale * 16));
  }
  int px(float fraction) const { return std::max(1, cvRound(fraction * size)); }
  cv::Mat soften(cv::Mat m, float sigma_fraction) const {
    cv::GaussianBlur(m, m, cv::Size(0, 0), std::max(0.5f, sigma_fraction * size));
    return m;
  }
};

std::vector<cv::Point> points(const FeatureCanvas& fc, const Landmarks2d& lm, int first, int last) {
  std::vector<cv::Point> out;
  for (int i = first; i <= last; ++i) out.push_back(fc.at(lm[i]));
  return out;
}

cv::Point2f mean_of(const Landmarks2d& lm, std::initializer_list<int> idx) {
  cv::Point2f c(0, 0);
  for (int i : idx) c += lm[i];
  return c / static_cast<float>(idx.size());
}

// img = img * (1 - s m) + colour * s m, with m scaled up to the image size.
void paint(cv::Mat& img, const cv::Mat& small_mask, const cv::Vec3f& colour, float strength) {
  cv::Mat m;
  cv::resize(small_mask, m, img.size(), 0, 0, cv::INTER_LINEAR);
  for (int y = 0; y < img.rows; ++y) {
    cv::Vec3f* p = img.ptr<cv::Vec3f>(y);
    const float* a = m.ptr<float>(y);
    for (int x = 0; x < img.cols; ++x) {
      const float s = std::clamp(a[x] * strength, 0.f, 1.f);
      p[x] = p[x] * (1.f - s) + colour * s;
    }
  }
}

}  // namespace

cv::Mat make_skin_texture(const FaceUvLayout& layout, const SkinRecipe& r) {
  const int S = layout.size;
  const Landmarks2d& lm = layout.landmarks;
  const FeatureCanvas fc(S);
  const cv::Vec3f base = unit(r.base);
  cv::Mat img(S, S, CV_32FC3, cv::Scalar(base[0], base[1], base[2]));
  const int shift = 4;  // the fractional bits of FeatureCanvas::at

  // Shade under the jaw: everything below the jaw polyline (landmarks 1-17), softly.
  {
    cv::Mat m = fc.blank();
    std::vector<cv::Point> poly = points(fc, lm, 0, 16);
    poly.push_back(cv::Point(poly.back().x, fc.size * 16));
    poly.push_back(cv::Point(poly.front().x, fc.size * 16));
    cv::fillPoly(m, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(1), cv::LINE_AA, shift);
    paint(img, fc.soften(m, 0.04f), cv::Vec3f(0, 0, 0), r.jaw_shade);
  }
  // Cheeks: centred between the jaw (landmarks 3, 4 / 14, 15) and the nose wing and lip
  // corner (32, 49 / 36, 55).
  {
    cv::Mat m = fc.blank();
    const float radius = 0.45f * static_cast<float>(cv::norm(lm[2] - lm[31])) * fc.scale;
    for (const cv::Point2f& c : {mean_of(lm, {2, 3, 31, 48, 31}), mean_of(lm, {14, 13, 35, 54, 35})})
      cv::circle(m, fc.at(c), cvRound(radius * 16), cv::Scalar(1), cv::FILLED, cv::LINE_AA, shift);
    paint(img, fc.soften(m, 0.025f), unit(r.cheeks), r.cheek_strength);
  }
  // Nose tip (landmark 31) and the nostril base (32-36).
  {
    cv::Mat m = fc.blank();
    const float radius = 0.6f * static_cast<float>(cv::norm(lm[31] - lm[35])) * fc.scale;
    cv::circle(m, fc.at(mean_of(lm, {30, 33})), cvRound(radius * 16), cv::Scalar(1), cv::FILLED, cv::LINE_AA,
               shift);
    paint(img, fc.soften(m, 0.012f), unit(r.cheeks), r.nose_strength);
  }
  // Lips: the outer lip polygon.
  {
    cv::Mat m = fc.blank();
    cv::fillPoly(m, std::vector<std::vector<cv::Point>>{points(fc, lm, 48, 59)}, cv::Scalar(1), cv::LINE_AA,
                 shift);
    paint(img, fc.soften(m, 0.003f), unit(r.lips), r.lip_strength);
  }
  // Brows: thick strokes, thinning towards the temples is not worth the code.
  {
    cv::Mat m = fc.blank();
    const int thick = fc.px(0.016f);
    cv::polylines(m, std::vector<std::vector<cv::Point>>{points(fc, lm, 17, 21), points(fc, lm, 22, 26)}, false,
                  cv::Scalar(1), thick, cv::LINE_AA, shift);
    paint(img, fc.soften(m, 0.004f), unit(r.brows), r.brow_strength);
  }
  // Lash line along the upper lids.
  {
    cv::Mat m = fc.blank();
    cv::polylines(m, std::vector<std::vector<cv::Point>>{points(fc, lm, 36, 39), points(fc, lm, 42, 45)}, false,
                  cv::Scalar(1), fc.px(0.004f), cv::LINE_AA, shift);
    paint(img, fc.soften(m, 0.0015f), unit(r.lashes), r.lash_strength);
  }

  cv::RNG rng(r.seed);
  // Freckles: small round spots, drawn at full resolution (they are the fine detail).
  if (r.freckles > 0) {
    cv::Mat m = cv::Mat::zeros(S, S, CV_32F);
    const float unit_px = S / 2048.f;
    for (int i = 0; i < r.freckles; ++i) {
      const cv::Point2f c(rng.uniform(0.f, static_cast<float>(S)), rng.uniform(0.f, static_cast<float>(S)));
      const float radius = rng.uniform(2.f, 7.f) * unit_px;
      cv::circle(m, cv::Point(cvRound(c.x * 16), cvRound(c.y * 16)), std::max(8, cvRound(radius * 16)),
                 cv::Scalar(rng.uniform(0.4, 0.9)), cv::FILLED, cv::LINE_AA, shift);
    }
    paint(img, m, unit(r.brows), 0.5f);
  }
  // Brightness modulation: a few large blotches and per-texel pores.
  {
    cv::Mat blotch(12, 12, CV_32F);
    rng.fill(blotch, cv::RNG::UNIFORM, -1.0, 1.0);
    cv::resize(blotch, blotch, cv::Size(S, S), 0, 0, cv::INTER_CUBIC);
    cv::Mat pores(S, S, CV_32F);
    rng.fill(pores, cv::RNG::NORMAL, 0.0, 1.0);
    cv::GaussianBlur(pores, pores, cv::Size(0, 0), std::max(0.5, 0.9 * S / 2048.0));
    // A blur of unit white noise with sigma s has standard deviation ~1 / (2 sqrt(pi) s).
    const float pore_gain = r.pores * 2.f * std::sqrt(static_cast<float>(CV_PI)) *
                            static_cast<float>(std::max(0.5, 0.9 * S / 2048.0));
    for (int y = 0; y < S; ++y) {
      cv::Vec3f* p = img.ptr<cv::Vec3f>(y);
      const float* b = blotch.ptr<float>(y);
      const float* n = pores.ptr<float>(y);
      for (int x = 0; x < S; ++x) p[x] *= 1.f + r.blotch * b[x] + pore_gain * n[x];
    }
  }
  // Fade to the base tone towards the head border, and the base tone beyond it.
  {
    cv::Mat inside_small;
    cv::resize(~layout.outside, inside_small, cv::Size(fc.size, fc.size), 0, 0, cv::INTER_AREA);
    cv::Mat dist;
    cv::distanceTransform(inside_small > 127, dist, cv::DIST_L2, 3);
    cv::Mat fade = cv::min(dist / std::max(1.f, r.border_fade * fc.size), 1.0);
    cv::resize(fade, fade, cv::Size(S, S), 0, 0, cv::INTER_LINEAR);
    for (int y = 0; y < S; ++y) {
      cv::Vec3f* p = img.ptr<cv::Vec3f>(y);
      const float* f = fade.ptr<float>(y);
      const uint8_t* out = layout.outside.ptr<uint8_t>(y);
      for (int x = 0; x < S; ++x) p[x] = out[x] ? base : base + (p[x] - base) * f[x];
    }
  }
  cv::Mat out;
  img.convertTo(out, CV_8UC3, 255.0);
  return out;
}

EyeTextureLayout eye_texture_layout(const FaceModel& model, int size, const EyeColours& c) {
  EyeTextureLayout out;
  out.part = cv::Mat(size, size, CV_8U, cv::Scalar(0));
  out.factor = cv::Mat(size, size, CV_32F, cv::Scalar(1));
  const auto& x = model.neutral();
  const auto& tri = model.triangles();
  const auto& tuv = model.triangle_uv();
  const auto& uv = model.uv();
  for (int g : {kEyeballLeft, kEyeballRight}) {
    const GeometryRange& range = model.geometries()[g];
    // The eye's centre and forward axis: the middle of its bounding box and its
    // front-most vertex.
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = -lo, front(0, 0, -1e9f);
    int front_vertex = range.v_first;
    for (int v = range.v_first; v <= range.v_last; ++v) {
      const Eigen::Vector3f p(&x[3 * v]);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      if (p.z() > front.z()) {
        front = p;
        front_vertex = v;
      }
    }
    const Eigen::Vector3f centre = 0.5f * (lo + hi);
    const Eigen::Vector3f axis = (front - centre).normalized();
    const Eigen::Vector3f side = axis.cross(Eigen::Vector3f::UnitY()).normalized();
    const Eigen::Vector3f up = side.cross(axis);
    // An ICT eyeball is two surfaces sharing one UV layout: the outer sphere (sclera and
    // the cornea, which ICT's own shader makes clear) and, behind the cornea, the iris
    // disc; their UVs overlap. Drawn opaque, the outer sphere is what shows, so it is
    // painted last. The two are separate pieces of mesh: the outer one is the piece
    // that holds the front-most vertex (the cornea's apex).
    std::vector<int> parent(range.v_last - range.v_first + 1);
    std::iota(parent.begin(), parent.end(), 0);
    const auto root = [&](int v) {
      while (parent[v] != v) v = parent[v] = parent[parent[v]];
      return v;
    };
    std::vector<int> triangles;
    for (int t = 0; t < model.num_triangles(); ++t) {
      if (model.geometry_of_polygon(model.triangle_polygon()[t]) != g) continue;
      triangles.push_back(t);
      for (int k = 1; k < 3; ++k)
        parent[root(tri[3 * t + k] - range.v_first)] = root(tri[3 * t] - range.v_first);
    }
    const int outer = root(front_vertex - range.v_first);
    std::stable_partition(triangles.begin(), triangles.end(),
                          [&](int t) { return root(tri[3 * t] - range.v_first) != outer; });
    for (int t : triangles) {
      cv::Point2f q[3];
      Eigen::Vector3f P[3];
      for (int k = 0; k < 3; ++k) {
        const int i = tuv[3 * t + k];
        q[k] = uv_to_texel(uv[2 * i], uv[2 * i + 1], size);
        P[k] = Eigen::Vector3f(&x[3 * tri[3 * t + k]]);
      }
      const cv::Point2f e1 = q[1] - q[0], e2 = q[2] - q[0];
      const float det = e1.cross(e2);
      if (std::abs(det) < 1e-9f) continue;
      for_each_triangle_span(q, size, size, [&](int y, int x0, int x1) {
        uint8_t* part = out.part.ptr<uint8_t>(y);
        float* factor = out.factor.ptr<float>(y);
        for (int xx = x0; xx < x1; ++xx) {
          const cv::Point2f d = cv::Point2f(xx + 0.5f, y + 0.5f) - q[0];
          const float b1 = d.cross(e2) / det, b2 = e1.cross(d) / det;
          const Eigen::Vector3f p = P[0] + b1 * (P[1] - P[0]) + b2 * (P[2] - P[0]) - centre;
          const float along = p.dot(axis);
          const float rs = p.dot(side), ru = p.dot(up);
          const float radial = std::sqrt(rs * rs + ru * ru);
          part[xx] = EyeTextureLayout::kSclera;
          factor[xx] = 1.f;
          if (along > 0 && radial < c.pupil_radius_cm) {
            part[xx] = EyeTextureLayout::kPupil;
          } else if (along > 0 && radial < c.iris_radius_cm) {
            // Darker towards the limbus, with fine radial streaks.
            const float ring = (radial - c.pupil_radius_cm) / (c.iris_radius_cm - c.pupil_radius_cm);
            const float streak = 0.08f * std::sin(48.f * std::atan2(ru, rs));
            part[xx] = EyeTextureLayout::kIris;
            factor[xx] = 1.05f - 0.35f * ring * ring + streak;
          } else if (along < 0) {
            factor[xx] = 1.f + 0.15f * along;  // duller backwards: unseen anyway
          }
        }
      });
    }
  }
  return out;
}

cv::Mat paint_eye_texture(const EyeTextureLayout& layout, const EyeColours& c) {
  const cv::Vec3f colour[3] = {c.sclera, c.iris, c.pupil};
  cv::Mat out(layout.part.size(), CV_8UC3);
  for (int y = 0; y < out.rows; ++y) {
    const uint8_t* part = layout.part.ptr<uint8_t>(y);
    const float* factor = layout.factor.ptr<float>(y);
    cv::Vec3b* row = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < out.cols; ++x) {
      const cv::Vec3f col = colour[part[x]] * factor[x];
      row[x] = cv::Vec3b(cv::saturate_cast<uint8_t>(col[0]), cv::saturate_cast<uint8_t>(col[1]),
                         cv::saturate_cast<uint8_t>(col[2]));
    }
  }
  return out;
}

cv::Mat make_eye_texture(const FaceModel& model, int size, const EyeColours& c) {
  return paint_eye_texture(eye_texture_layout(model, size, c), c);
}

}  // namespace headcast
