#include "core/texture/view_alignment.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/common/error.h"
#include "core/model/face_model.h"
#include "core/render/rasterizer.h"
#include "core/texture/image_band.h"

namespace headcast {
namespace {

constexpr double kPi = 3.14159265358979323846;

// One side view against the reference on one band level: Gauss-Newton from a camera.
class Aligner {
 public:
  Aligner(const std::vector<Eigen::Vector3d>& points, const std::vector<float>& reference_values,
          const ImageBand& band, const ViewAlignmentParams& p, double sigma)
      : points_(points), ref_(reference_values), band_(band), p_(p), sigma_(sigma) {}

  // The robust cost of a camera (photometric part plus the prior on xi_total).
  double cost(const Camera& c, const Eigen::Matrix<double, 6, 1>& xi_total, double scale) const {
    double sum = 0;
    for (size_t i = 0; i < points_.size(); ++i) {
      float h;
      const double e = (band_.sample(c.project(points_[i]), h) ? scale * h - ref_[i] : 0) / sigma_;
      sum += huber(e);
    }
    return sum + prior(xi_total);
  }

  // Half the motion's squared norm in prior standard deviations, as the Gauss-Newton steps
  // minimise it (as the data's Huber cost is half the squared residual near 0). It was the
  // whole norm here, which only decided whether a level's result is kept: halving it
  // changed no measure of the tuning heads (docs/EVALUATION.md).
  double prior(const Eigen::Matrix<double, 6, 1>& xi) const {
    const double wsd = p_.rotation_sd_deg * kPi / 180, tsd = p_.translation_sd_cm;
    return 0.5 *
           (xi.head<3>().squaredNorm() / (wsd * wsd) + xi.tail<3>().squaredNorm() / (tsd * tsd));
  }

  // Gauss-Newton steps; xi_total accumulates the motion from the landmarks' camera. Each
  // step's pass also gives the robust cost of the camera it starts from: once a step has
  // lowered it by less than min_gain (relative), the last camera is kept and the rest
  // skipped. On the evaluation heads the cost is flat after 3-5 of the 8 steps (the later
  // ones drift along directions it barely sees); a camera that is several pixels off keeps
  // gaining and takes them all.
  Camera run(Camera c, Eigen::Matrix<double, 6, 1>& xi_total, double scale) const {
    const double wsd = p_.rotation_sd_deg * kPi / 180, tsd = p_.translation_sd_cm;
    constexpr double kMinGain = 1e-4;
    Camera last = c;
    Eigen::Matrix<double, 6, 1> last_xi = xi_total;
    double last_cost = std::numeric_limits<double>::infinity();
    for (int it = 0; it <= p_.iterations_per_level; ++it) {
      Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
      double cost = 0;
      for (size_t i = 0; i < points_.size(); ++i) {
        const Eigen::Vector3d X = c.to_camera(points_[i]);
        if (X.z() <= 0) continue;
        const Eigen::Vector2d u(c.fx * X.x() / X.z() + c.cx, c.fy * X.y() / X.z() + c.cy);
        float h, gx, gy;
        if (!band_.sample(u, h, gx, gy)) continue;
        const double e = (scale * h - ref_[i]) / sigma_;
        // d u / d X_c, then d X_c / d (w, d) = [-[X_c]x | I].
        const Eigen::RowVector3d gX =
            (scale / sigma_) * Eigen::RowVector2d(gx, gy) * c.projection_jacobian(X);
        Eigen::Matrix<double, 1, 6> J;
        J.head<3>() = X.transpose().cross(gX);  // gX . (w x X) = w . (X x gX)
        J.tail<3>() = gX;
        const double a = std::abs(e), w = a <= p_.huber_k ? 1.0 : p_.huber_k / a;
        cost += huber_of(a, p_.huber_k);
        H.noalias() += w * J.transpose() * J;
        g.noalias() += w * J.transpose() * e;
      }
      cost += prior(xi_total);
      if (cost > last_cost * (1 - kMinGain)) {
        // The last step gained (almost) nothing: keep the better of the two cameras.
        if (cost > last_cost) {
          c = last;
          xi_total = last_xi;
        }
        break;
      }
      // The camera a further step would start from is not costed: steps stop here.
      if (it == p_.iterations_per_level) break;
      last = c;
      last_xi = xi_total;
      last_cost = cost;
      // The prior on the total motion, linearised at xi_total (w composes to first order).
      for (int j = 0; j < 3; ++j) {
        H(j, j) += 1 / (wsd * wsd);
        g(j) += xi_total(j) / (wsd * wsd);
        H(j + 3, j + 3) += 1 / (tsd * tsd);
        g(j + 3) += xi_total(j + 3) / (tsd * tsd);
      }
      const Eigen::Matrix<double, 6, 1> step = -H.ldlt().solve(g);
      if (!step.allFinite()) break;
      c = c.moved(step.head<3>(), step.tail<3>());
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
  const ImageBand& band_;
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
                                 const ViewAlignmentParams& p, ViewSamplingCache* cache) {
  check_views_with_cameras(model, x, views, reference, "view alignment");
  ViewSamplingCache own;
  ViewSamplingCache& sampled = cache ? *cache : own;
  const size_t K = views.size();
  ViewAlignment out;
  out.shift_px.assign(K, 0);
  out.points.assign(K, 0);
  out.cost_before.assign(K, 0);
  out.cost_after.assign(K, 0);
  out.residual_sd.assign(K, 0);
  if (K < 2 || p.detail_sigma_px.empty()) return out;

  const std::vector<int32_t> triangles = visible_triangles(model);
  const MeshView mesh{x.data(),         model.num_vertices(),
                      triangles.data(), static_cast<int>(triangles.size() / 3),
                      nullptr,          nullptr};
  const std::vector<float> normals = vertex_normals(mesh);
  std::vector<ViewSupport> support;
  for (const TextureView& v : views) support.push_back(sampled.support(v, mesh));

  const TextureView& ref = views[reference];
  std::vector<const ImageBand*> ref_bands;
  for (double s : p.detail_sigma_px) ref_bands.push_back(&sampled.band(ref, s, p.shading_sigma_px));
  const GeometryRange& face = model.geometries()[kFace];
  for (size_t k = 0; k < K; ++k) {
    if (k == reference) continue;
    TextureView& view = views[k];
    // The face vertices both views see well.
    std::vector<Eigen::Vector3d> points;
    for (int v = face.v_first; v <= face.v_last; ++v) {
      const Eigen::Vector3d pos(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
      const Eigen::Vector3d n(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]);
      if (support[reference].sees(ref, pos, n, p.min_cos) &&
          support[k].sees(view, pos, n, p.min_cos))
        points.push_back(pos);
    }
    out.points[k] = static_cast<int>(points.size());
    if (static_cast<int>(points.size()) < p.min_points) continue;

    const Camera start = view.camera;
    Camera c = start;
    Eigen::Matrix<double, 6, 1> xi = Eigen::Matrix<double, 6, 1>::Zero();
    double before = 0, after = 0;
    for (size_t level = 0; level < p.detail_sigma_px.size(); ++level) {
      const ImageBand& band = sampled.band(view, p.detail_sigma_px[level], p.shading_sigma_px);
      std::vector<float> refv(points.size(), 0.f);
      std::vector<double> ref_abs, own_abs;
      for (size_t i = 0; i < points.size(); ++i) {
        float a = 0, b = 0;
        ref_bands[level]->sample(ref.camera.project(points[i]), a);
        refv[i] = a;
        ref_abs.push_back(a);
        if (band.sample(c.project(points[i]), b)) own_abs.push_back(b);
      }
      // Contrast of the band in each view (MAD), matched; the residuals' spread at the start.
      const double own_sd = robust_sd(own_abs);
      const double scale = own_sd > 1e-6 ? robust_sd(ref_abs) / own_sd : 1.0;
      std::vector<double> e0;
      for (size_t i = 0; i < points.size(); ++i) {
        float b;
        if (band.sample(c.project(points[i]), b)) e0.push_back(scale * b - refv[i]);
      }
      const double sigma = std::max(1e-3, robust_sd(e0));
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
      if (level + 1 == p.detail_sigma_px.size()) {
        std::vector<double> e;
        for (size_t i = 0; i < points.size(); ++i) {
          float b;
          if (band.sample(c.project(points[i]), b)) e.push_back(scale * b - refv[i]);
        }
        out.residual_sd[k] = robust_sd(e);
      }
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
