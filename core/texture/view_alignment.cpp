#include "core/texture/view_alignment.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/model/face_model.h"
#include "core/render/head_render.h"  // visible_surface_mask
#include "core/render/rasterizer.h"
#include "core/texture/depth_buffer.h"
#include "core/texture/texture_evaluation.h"  // landmark_hull_mask

namespace headcast {
namespace {

constexpr double kPi = 3.14159265358979323846;

// What a view offers the alignment: where on it points may be sampled (inside the
// landmark hull and the rendered head, clear of its silhouette) and its z-buffer.
struct ViewSupport {
  cv::Mat region;  // CV_8U
  cv::Mat depth;   // CV_32F
};

ViewSupport support_of(const TextureView& v, const MeshView& mesh) {
  ViewSupport s;
  s.region = landmark_hull_mask(v.image.size(), v.landmarks);
  render_depth(mesh, v.camera, s.depth);
  cv::Mat inside = s.depth < std::numeric_limits<float>::infinity();
  cv::erode(inside, inside, cv::Mat(), cv::Point(-1, -1), 4);
  s.region &= inside;
  return s;
}

// Whether the view sees the point well: in its region, not hidden, facing it.
bool sees(const TextureView& v, const ViewSupport& s, const Eigen::Vector3d& x,
          const Eigen::Vector3d& n, float min_cos) {
  const Eigen::Vector3d c = v.camera.to_camera(x);
  if (c.z() <= 0) return false;
  const Eigen::Vector2d px = v.camera.project(x);
  const int ix = static_cast<int>(std::floor(px.x())), iy = static_cast<int>(std::floor(px.y()));
  if (ix < 0 || iy < 0 || ix >= v.image.cols || iy >= v.image.rows) return false;
  if (!s.region.at<uint8_t>(iy, ix)) return false;
  if (c.z() > s.depth.at<float>(iy, ix) * 1.005f + 0.3f) return false;
  return -(v.camera.R * n).dot(c.normalized()) >= min_cos;
}

// The band-passed grey image and its gradient (CV_32F each), over the face's part of the
// view only (origin: its top-left pixel in the view), which is what makes it cheap.
struct Band {
  cv::Mat value, dx, dy;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
};

Band band_of(const TextureView& v, double detail_sigma, double shading_sigma) {
  std::vector<cv::Point2f> pts(v.landmarks.begin(), v.landmarks.end());
  const int margin = static_cast<int>(std::ceil(3 * shading_sigma)) + 4;
  const cv::Rect roi =
      (cv::boundingRect(pts) + cv::Size(2 * margin, 2 * margin) - cv::Point(margin, margin)) &
      cv::Rect(0, 0, v.image.cols, v.image.rows);
  cv::Mat grey, fine, coarse;
  cv::cvtColor(v.image(roi), grey, cv::COLOR_BGR2GRAY);
  grey.convertTo(grey, CV_32F);
  cv::GaussianBlur(grey, fine, cv::Size(), detail_sigma);
  cv::GaussianBlur(grey, coarse, cv::Size(), shading_sigma);
  Band b;
  b.origin = Eigen::Vector2d(roi.x, roi.y);
  b.value = fine - coarse;
  cv::Sobel(b.value, b.dx, CV_32F, 1, 0, 3, 1.0 / 8);
  cv::Sobel(b.value, b.dy, CV_32F, 0, 1, 3, 1.0 / 8);
  return b;
}

// Bilinear sample of m, whose top-left pixel is the view's pixel `origin`; false outside.
bool bilinear(const cv::Mat& m, const Eigen::Vector2d& origin, const Eigen::Vector2d& p,
              float& out) {
  // Pixel centres sit at +0.5 (camera.h: the origin is the top-left pixel's corner).
  const double x = p.x() - 0.5 - origin.x(), y = p.y() - 0.5 - origin.y();
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= m.cols || y0 + 1 >= m.rows) return false;
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const float* r0 = m.ptr<float>(y0);
  const float* r1 = m.ptr<float>(y0 + 1);
  out =
      (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
  return true;
}

double median_abs(std::vector<double> v) {
  if (v.empty()) return 0;
  for (double& x : v) x = std::abs(x);
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return v[m];
}

Camera moved(const Camera& c, const Eigen::Matrix<double, 6, 1>& xi) {
  Camera out = c;
  const Eigen::Vector3d w = xi.head<3>();
  const double angle = w.norm();
  const Eigen::Matrix3d dR = angle > 0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                                       : Eigen::Matrix3d::Identity();
  out.R = dR * c.R;
  out.t = dR * c.t + xi.tail<3>();
  return out;
}

// One side view against the reference on one band level: Gauss-Newton from `camera`.
struct LevelResult {
  Camera camera;
  double cost_before = 0, cost_after = 0;
};

class Aligner {
 public:
  Aligner(const std::vector<Eigen::Vector3d>& points, const std::vector<float>& reference_values,
          const Band& band, const ViewAlignmentParams& p, double sigma)
      : points_(points), ref_(reference_values), band_(band), p_(p), sigma_(sigma) {}

  // The robust cost of a camera (photometric part plus the prior on xi_total).
  double cost(const Camera& c, const Eigen::Matrix<double, 6, 1>& xi_total, double scale) const {
    double sum = 0;
    for (size_t i = 0; i < points_.size(); ++i) {
      float h;
      const double e =
          (bilinear(band_.value, band_.origin, c.project(points_[i]), h) ? scale * h - ref_[i]
                                                                         : 0) /
          sigma_;
      sum += huber(e);
    }
    return sum + prior(xi_total);
  }

  double prior(const Eigen::Matrix<double, 6, 1>& xi) const {
    const double wsd = p_.rotation_sd_deg * kPi / 180, tsd = p_.translation_sd_cm;
    return xi.head<3>().squaredNorm() / (wsd * wsd) + xi.tail<3>().squaredNorm() / (tsd * tsd);
  }

  // Gauss-Newton steps; xi_total accumulates the motion from the landmarks' camera.
  Camera run(Camera c, Eigen::Matrix<double, 6, 1>& xi_total, double scale) const {
    const double wsd = p_.rotation_sd_deg * kPi / 180, tsd = p_.translation_sd_cm;
    for (int it = 0; it < p_.iterations_per_level; ++it) {
      Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
      for (size_t i = 0; i < points_.size(); ++i) {
        const Eigen::Vector3d X = c.to_camera(points_[i]);
        if (X.z() <= 0) continue;
        const Eigen::Vector2d u(c.fx * X.x() / X.z() + c.cx, c.fy * X.y() / X.z() + c.cy);
        float h, gx, gy;
        if (!bilinear(band_.value, band_.origin, u, h) ||
            !bilinear(band_.dx, band_.origin, u, gx) || !bilinear(band_.dy, band_.origin, u, gy))
          continue;
        const double e = (scale * h - ref_[i]) / sigma_;
        const double iz = 1.0 / X.z();
        // d u / d X_c, then d X_c / d (w, d) = [-[X_c]x | I].
        Eigen::Matrix<double, 2, 3> Jp;
        Jp << c.fx * iz, 0, -c.fx * X.x() * iz * iz, 0, c.fy * iz, -c.fy * X.y() * iz * iz;
        const Eigen::RowVector3d gX = (scale / sigma_) * Eigen::RowVector2d(gx, gy) * Jp;
        Eigen::Matrix<double, 1, 6> J;
        J.head<3>() = X.transpose().cross(gX);  // gX . (w x X) = w . (X x gX)
        J.tail<3>() = gX;
        const double a = std::abs(e), w = a <= p_.huber_k ? 1.0 : p_.huber_k / a;
        H.noalias() += w * J.transpose() * J;
        g.noalias() += w * J.transpose() * e;
      }
      // The prior on the total motion, linearised at xi_total (w composes to first order).
      for (int j = 0; j < 3; ++j) {
        H(j, j) += 1 / (wsd * wsd);
        g(j) += xi_total(j) / (wsd * wsd);
        H(j + 3, j + 3) += 1 / (tsd * tsd);
        g(j + 3) += xi_total(j + 3) / (tsd * tsd);
      }
      const Eigen::Matrix<double, 6, 1> step = -H.ldlt().solve(g);
      if (!step.allFinite()) break;
      c = moved(c, step);
      xi_total += step;
      if (step.head<3>().norm() < 1e-5 && step.tail<3>().norm() < 1e-4) break;
    }
    return c;
  }

 private:
  static double huber_of(double a, double k) { return a <= k ? 0.5 * a * a : k * (a - 0.5 * k); }
  double huber(double e) const { return huber_of(std::abs(e), p_.huber_k); }

  const std::vector<Eigen::Vector3d>& points_;
  const std::vector<float>& ref_;
  const Band& band_;
  const ViewAlignmentParams& p_;
  double sigma_;
};

double mean_shift_px(const Camera& a, const Camera& b, const std::vector<Eigen::Vector3d>& points) {
  double sum = 0;
  for (const Eigen::Vector3d& x : points) sum += (a.project(x) - b.project(x)).norm();
  return points.empty() ? 0 : sum / points.size();
}

}  // namespace

ViewAlignment align_view_cameras(const FaceModel& model, const std::vector<float>& x,
                                 std::vector<TextureView>& views, size_t reference,
                                 const ViewAlignmentParams& p) {
  if (x.size() != static_cast<size_t>(model.num_vertices()) * 3)
    throw Error("view alignment: the mesh has the wrong number of vertices");
  if (reference >= views.size())
    throw Error("view alignment: the reference view is not one of the views");
  for (size_t k = 0; k < views.size(); ++k)
    if (views[k].image.type() != CV_8UC3 || views[k].image.empty())
      throw Error("view alignment: view " + std::to_string(k) + " is not an 8-bit BGR image");
    else if (views[k].camera.width != views[k].image.cols ||
             views[k].camera.height != views[k].image.rows)
      throw Error("view alignment: view " + std::to_string(k) +
                  "'s camera is not the size of its image");
  const size_t K = views.size();
  ViewAlignment out;
  out.shift_px.assign(K, 0);
  out.points.assign(K, 0);
  out.cost_before.assign(K, 0);
  out.cost_after.assign(K, 0);
  if (K < 2 || p.detail_sigma_px.empty()) return out;

  const std::vector<uint8_t> visible = visible_surface_mask(model);
  std::vector<int32_t> triangles;
  for (int t = 0; t < model.num_triangles(); ++t)
    if (visible[t])
      triangles.insert(triangles.end(), &model.triangles()[3 * t], &model.triangles()[3 * t + 3]);
  const MeshView mesh{x.data(),         model.num_vertices(),
                      triangles.data(), static_cast<int>(triangles.size() / 3),
                      nullptr,          nullptr};
  const std::vector<float> normals = vertex_normals(mesh);
  std::vector<ViewSupport> support;
  for (const TextureView& v : views) support.push_back(support_of(v, mesh));

  const TextureView& ref = views[reference];
  std::vector<Band> ref_bands;
  for (double s : p.detail_sigma_px) ref_bands.push_back(band_of(ref, s, p.shading_sigma_px));
  const GeometryRange& face = model.geometries()[kFace];
  for (size_t k = 0; k < K; ++k) {
    if (k == reference) continue;
    TextureView& view = views[k];
    // The face vertices both views see well.
    std::vector<Eigen::Vector3d> points;
    for (int v = face.v_first; v <= face.v_last; ++v) {
      const Eigen::Vector3d pos(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
      const Eigen::Vector3d n(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]);
      if (sees(ref, support[reference], pos, n, p.min_cos) &&
          sees(view, support[k], pos, n, p.min_cos))
        points.push_back(pos);
    }
    out.points[k] = static_cast<int>(points.size());
    if (static_cast<int>(points.size()) < p.min_points) continue;

    const Camera start = view.camera;
    Camera c = start;
    Eigen::Matrix<double, 6, 1> xi = Eigen::Matrix<double, 6, 1>::Zero();
    double before = 0, after = 0;
    for (size_t level = 0; level < p.detail_sigma_px.size(); ++level) {
      const Band band = band_of(view, p.detail_sigma_px[level], p.shading_sigma_px);
      std::vector<float> refv(points.size(), 0.f), own;
      std::vector<double> ref_abs, own_abs;
      for (size_t i = 0; i < points.size(); ++i) {
        float a = 0, b = 0;
        bilinear(ref_bands[level].value, ref_bands[level].origin, ref.camera.project(points[i]), a);
        refv[i] = a;
        ref_abs.push_back(a);
        if (bilinear(band.value, band.origin, c.project(points[i]), b)) own_abs.push_back(b);
      }
      // Contrast of the band in each view (MAD), matched; the residuals' spread at the start.
      const double own_mad = median_abs(own_abs);
      const double scale = own_mad > 1e-6 ? median_abs(ref_abs) / own_mad : 1.0;
      std::vector<double> e0;
      for (size_t i = 0; i < points.size(); ++i) {
        float b;
        if (bilinear(band.value, band.origin, c.project(points[i]), b))
          e0.push_back(scale * b - refv[i]);
      }
      const double sigma = std::max(1e-3, 1.4826 * median_abs(e0));
      const Aligner aligner(points, refv, band, p, sigma);
      const double level_before = aligner.cost(c, xi, scale);
      Eigen::Matrix<double, 6, 1> xi_new = xi;
      const Camera next = aligner.run(c, xi_new, scale);
      const double level_after = aligner.cost(next, xi_new, scale);
      if (level == 0) before = level_before;
      if (level_after < level_before) {
        c = next;
        xi = xi_new;
        after = level_after;
      } else {
        after = level_before;
      }
      if (level == 0) out.cost_before[k] = before;
    }
    out.cost_after[k] = after;
    const double shift = mean_shift_px(c, start, points);
    if (shift > p.max_shift_px) continue;
    view.camera = c;
    out.shift_px[k] = shift;
  }
  return out;
}

}  // namespace headcast
