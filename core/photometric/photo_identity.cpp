#include "core/photometric/photo_identity.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/model/face_model.h"
#include "core/render/rasterizer.h"
#include "core/texture/image_band.h"

namespace headcast {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kPose = 6;  // a side camera's motion: rotation w, translation d

// 255 inside the hull of landmarks 18-68, grown by margin_iod times the eye distance. The
// hull is convex, so growing it by a disc is the hull of its corners moved around a circle
// (a 24-gon, within 1 % of the radius): as exact as a morphological dilation with an
// elliptic kernel of that size, which cost ~8 ms a view.
cv::Mat inner_face(const TextureView& v, double margin_iod) {
  std::vector<cv::Point2f> pts, hull;
  for (int i = 17; i < kNumLandmarks; ++i) pts.push_back(v.landmarks[i]);
  cv::convexHull(pts, hull);
  const double grow = std::max(0.0, margin_iod * cv::norm(v.landmarks[36] - v.landmarks[45]));
  std::vector<cv::Point2f> grown;
  constexpr int kSides = 24;
  for (const cv::Point2f& p : hull)
    for (int a = 0; a < kSides; ++a) {
      const double t = 2 * kPi * a / kSides;
      grown.emplace_back(float(p.x + grow * std::cos(t)), float(p.y + grow * std::sin(t)));
    }
  std::vector<cv::Point2f> outline;
  cv::convexHull(grown, outline);
  std::vector<cv::Point> corners;
  for (const cv::Point2f& p : outline) corners.emplace_back(cvRound(p.x), cvRound(p.y));
  cv::Mat m(v.image.size(), CV_8U, cv::Scalar(0));
  cv::fillConvexPoly(m, corners, cv::Scalar(255));
  return m;
}

// Per vertex, whether the view's solved expression moves it by more than limit_cm.
std::vector<uint8_t> moved_by_expression(const FaceModel& model, const std::vector<float>& weights,
                                         double limit_cm) {
  std::vector<uint8_t> moved(model.num_vertices(), 0);
  if (limit_cm <= 0 || static_cast<int>(weights.size()) != model.num_expressions()) return moved;
  std::vector<float> d(3 * static_cast<size_t>(model.num_vertices()), 0.f);
  model.add_expression(weights, d);
  const double limit2 = limit_cm * limit_cm;
  for (int v = 0; v < model.num_vertices(); ++v) {
    const double n2 = double(d[3 * v]) * d[3 * v] + double(d[3 * v + 1]) * d[3 * v + 1] +
                      double(d[3 * v + 2]) * d[3 * v + 2];
    moved[v] = n2 > limit2;
  }
  return moved;
}

}  // namespace

PhotoIdentityResult refine_identity_photometric(
    const FaceModel& model, const LandmarkFitter& fitter, const LandmarkFitResult& start,
    const std::vector<float>& x_start, const std::vector<TextureView>& views,
    const PhotoIdentityParams& p, ViewSamplingCache* cache) {
  const Eigen::MatrixXf& B = fitter.face_basis();
  const std::vector<int>& fv = fitter.face_vertices();
  const int K = static_cast<int>(B.cols());
  if (start.coeffs.size() != K || start.information.rows() != K || start.information.cols() != K)
    throw Error("photometric identity: the start has no information matrix of the fitter's size");
  if (x_start.size() != model.neutral().size())
    throw Error("photometric identity: the start's shape is not of the model's size");
  if (!views.empty()) check_views_with_cameras(model, x_start, views, 0, "photometric identity");
  PhotoIdentityResult out;
  out.coeffs = start.coeffs;
  out.views = views;
  if (views.size() < 2) return out;
  size_t ref = 0;
  for (size_t k = 1; k < views.size(); ++k)
    if (std::abs(views[k].yaw_deg) < std::abs(views[ref].yaw_deg)) ref = k;
  std::vector<size_t> sides;
  for (size_t k = 0; k < views.size(); ++k)
    if (k != ref) sides.push_back(k);
  const int S = static_cast<int>(sides.size());
  const int N = K + kPose * S;

  ViewSamplingCache own;
  ViewSamplingCache& sampled = cache ? *cache : own;
  std::vector<const ImageBand*> bands;
  std::vector<cv::Mat> inner;
  for (const TextureView& v : views) {
    bands.push_back(&sampled.band(v, p.detail_sigma_px, p.shading_sigma_px));
    inner.push_back(inner_face(v, p.inner_margin_iod));
  }
  const std::vector<int32_t> triangles = visible_triangles(model);
  std::vector<std::vector<uint8_t>> moved;  // per view; empty without solved expressions
  if (start.expressions.size() == views.size())
    for (const auto& w : start.expressions)
      moved.push_back(moved_by_expression(model, w, p.expression_moved_cm));
  // Per side view, its contrast match s_k and noise sigma_k, fixed at the start so that
  // the cost keeps its scale over the iterations.
  std::vector<double> scale(S, 1.0), sigma(S, 0.0);
  std::vector<Eigen::Matrix<double, kPose, 1>> xi(S, Eigen::Matrix<double, kPose, 1>::Zero());
  const double wsd = p.rotation_sd_deg * kPi / 180, tsd = p.translation_sd_cm;

  // Which vertices each side view's pairs use is decided once, on the start's shape: the
  // identity's steps move the face by a millimetre or two, which changes what the views
  // see only at the border of the inner face, and the depth buffers and normals were most of
  // the time of every step. The positions themselves follow the identity (the basis is
  // linear: X_j(c) = X_j(c_start) + B_j (c - c_start)).
  std::vector<std::vector<int>> pairs(S);  // indices into fv
  {
    const MeshView mesh{x_start.data(),   model.num_vertices(),
                        triangles.data(), static_cast<int>(triangles.size() / 3),
                        nullptr,          nullptr};
    const std::vector<float> normals = vertex_normals(mesh);
    std::vector<ViewSupport> support;
    for (size_t k = 0; k < views.size(); ++k) {
      // The cache's masks are shared, not copied (cv::Mat): the inner face is cut from a
      // region of its own, so that the cache's stays as the alignment made it.
      support.push_back(sampled.support(out.views[k], mesh));
      cv::Mat region;
      cv::bitwise_and(support.back().region, inner[k], region);
      support.back().region = region;
    }
    auto at = [](const std::vector<float>& a, int v) {
      return Eigen::Vector3d(a[3 * v], a[3 * v + 1], a[3 * v + 2]);
    };
    for (int si = 0; si < S; ++si) {
      const size_t k = sides[si];
      for (size_t j = 0; j < fv.size(); j += static_cast<size_t>(std::max(1, p.vertex_step))) {
        const int v = fv[j];
        if (!moved.empty() && (moved[ref][v] || moved[k][v])) continue;
        const Eigen::Vector3d X = at(x_start, v), n = at(normals, v);
        if (support[ref].sees(out.views[ref], X, n, p.min_cos) &&
            support[k].sees(out.views[k], X, n, p.min_cos))
          pairs[si].push_back(static_cast<int>(j));
      }
    }
  }
  // The basis rows of the paired vertices, gathered once into one row-major block: a
  // vertex's 3 x K rows of the column-major face basis lie K cache lines apart, and every
  // step reads them twice per pair (position and Jacobian).
  std::vector<int> slot(fv.size(), -1);
  std::vector<int> gathered;  // indices into fv, in slot order
  for (const auto& list : pairs)
    for (const int j : list)
      if (slot[j] < 0) {
        slot[j] = static_cast<int>(gathered.size());
        gathered.push_back(j);
      }
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Bp(3 * gathered.size(), K);
  for (size_t u = 0; u < gathered.size(); ++u)
    Bp.middleRows<3>(3 * u) = B.middleRows<3>(3 * gathered[u]);
  Eigen::Index max_rows = 0;
  for (const auto& list : pairs) max_rows += static_cast<Eigen::Index>(list.size());
  // One column per pair (J^T: a pair's row is contiguous). Single precision for the normal
  // equations' rank update, which was half of a step in double: its terms are O(1) after
  // the division by sigma, and the 112 x 112 system is solved in double.
  Eigen::MatrixXf Jt(N, max_rows);
  Eigen::VectorXf r(max_rows);
  // One neutral head for all views (a view's expression only places its camera, in
  // ShapeMethods, and masks what it moved, above): the expressions the landmark fit gave
  // each view, applied to the sampled head per view, made the fit worse on the tuning heads (1.108
  // -> 1.211 mm in-model, 1.134 -> 1.185 on Surrey heads; docs/EVALUATION.md): their noise
  // misregisters the views.
  for (int it = 0; it < p.iterations; ++it) {
    const Eigen::VectorXf dc = (out.coeffs - start.coeffs).cast<float>();
    auto position = [&](int j) {
      const int v = fv[j];
      const Eigen::Vector3f d = Bp.middleRows<3>(3 * slot[j]) * dc;
      return Eigen::Vector3d(x_start[3 * v] + d.x(), x_start[3 * v + 1] + d.y(),
                             x_start[3 * v + 2] + d.z());
    };
    const TextureView& rv = out.views[ref];
    int rows = 0;
    for (int si = 0; si < S; ++si) {
      const TextureView& sv = out.views[sides[si]];
      const ImageBand& b0 = *bands[ref];
      const ImageBand& bk = *bands[sides[si]];
      struct Sample {
        int j;
        Eigen::Vector3d X;
        float h0, g0x, g0y, hk, gkx, gky;
      };
      std::vector<Sample> samples;
      samples.reserve(pairs[si].size());
      for (const int j : pairs[si]) {
        Sample s;
        s.j = j;
        s.X = position(j);
        if (!b0.sample(rv.camera.project(s.X), s.h0, s.g0x, s.g0y)) continue;
        if (!bk.sample(sv.camera.project(s.X), s.hk, s.gkx, s.gky)) continue;
        samples.push_back(s);
      }
      if (static_cast<int>(samples.size()) < p.min_points) continue;
      if (it == 0) {
        std::vector<double> h0, hk, e;
        for (const Sample& s : samples) {
          h0.push_back(s.h0);
          hk.push_back(s.hk);
        }
        const double sd_k = robust_sd(hk);
        scale[si] = sd_k > 1e-6 ? robust_sd(h0) / sd_k : 1.0;
        for (const Sample& s : samples) e.push_back(scale[si] * s.hk - s.h0);
        sigma[si] = std::max(1e-3, robust_sd(e));
        out.sigma_start += sigma[si] / S;
      }
      if (sigma[si] <= 0) continue;
      const double sw = std::sqrt(p.weight);
      for (const Sample& s : samples) {
        const Eigen::Vector3d& X = s.X;
        const double en = (scale[si] * s.hk - s.h0) / sigma[si];
        const double a = std::abs(en);
        const double f = sw * std::sqrt(a <= p.huber_k ? 1.0 : p.huber_k / a);
        // d e / d X_c of the side view and d e / d X (model frame) of both views.
        const Eigen::Vector3d Pk = sv.camera.to_camera(X);
        const Eigen::RowVector3d gk = (scale[si] / sigma[si]) * Eigen::RowVector2d(s.gkx, s.gky) *
                                      sv.camera.projection_jacobian(Pk);
        const Eigen::RowVector3d g0 = (1.0 / sigma[si]) * Eigen::RowVector2d(s.g0x, s.g0y) *
                                      rv.camera.projection_jacobian(rv.camera.to_camera(X));
        const Eigen::Vector3f dX =
            (f * (gk * sv.camera.R - g0 * rv.camera.R)).transpose().cast<float>();
        auto col = Jt.col(rows);
        col.head(K).noalias() = Bp.middleRows<3>(3 * slot[s.j]).transpose() * dX;
        // The side camera's motion: X_c -> X_c + w x X_c + d, so gk . (w x X_c) = w . (X_c x gk).
        col.tail(N - K).setZero();
        col.segment<3>(K + kPose * si) = (f * Pk.cross(gk.transpose())).cast<float>();
        col.segment<3>(K + kPose * si + 3) = (f * gk.transpose()).cast<float>();
        r(rows) = static_cast<float>(f * en);
        ++rows;
      }
    }
    out.points = rows;
    if (rows == 0) break;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(N, N);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(N);
    A.topLeftCorner(K, K) = start.information;
    b.head(K) = -start.information * (out.coeffs - start.coeffs);
    for (int si = 0; si < S; ++si)
      for (int j = 0; j < kPose; ++j) {
        const double prec = p.weight / (j < 3 ? wsd * wsd : tsd * tsd);
        A(K + kPose * si + j, K + kPose * si + j) += prec;
        b(K + kPose * si + j) -= prec * xi[si](j);
      }
    const auto J = Jt.leftCols(rows);
    Eigen::MatrixXf JJt = Eigen::MatrixXf::Zero(N, N);
    JJt.selfadjointView<Eigen::Lower>().rankUpdate(J);
    JJt.triangularView<Eigen::StrictlyUpper>() = JJt.transpose();
    A += JJt.cast<double>();
    b -= (J * r.head(rows)).cast<double>();
    const Eigen::VectorXd step = A.ldlt().solve(b);
    if (!step.allFinite()) break;
    out.coeffs += step.head(K);
    for (int si = 0; si < S; ++si) {
      const Eigen::Matrix<double, kPose, 1> d = step.segment<kPose>(K + kPose * si);
      Camera& c = out.views[sides[si]].camera;
      c = c.moved(d.head<3>(), d.tail<3>());
      xi[si] += d;
    }
  }
  return out;
}

}  // namespace headcast
