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

// 255 inside the hull of landmarks 18-68, grown by margin_iod times the eye distance.
cv::Mat inner_face(const TextureView& v, double margin_iod) {
  std::vector<cv::Point> pts, hull;
  for (int i = 17; i < kNumLandmarks; ++i)
    pts.emplace_back(cvRound(v.landmarks[i].x), cvRound(v.landmarks[i].y));
  cv::convexHull(pts, hull);
  cv::Mat m(v.image.size(), CV_8U, cv::Scalar(0));
  cv::fillConvexPoly(m, hull, cv::Scalar(255));
  const int grow = cvRound(margin_iod * cv::norm(v.landmarks[36] - v.landmarks[45]));
  if (grow > 0)
    cv::dilate(m, m,
               cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * grow + 1, 2 * grow + 1)));
  return m;
}

}  // namespace

PhotoIdentityResult refine_identity_photometric(const FaceModel& model,
                                                const LandmarkFitter& fitter,
                                                const LandmarkFitResult& start,
                                                const std::vector<TextureView>& views,
                                                const PhotoIdentityParams& p) {
  const Eigen::MatrixXf& B = fitter.face_basis();
  const std::vector<int>& fv = fitter.face_vertices();
  const int K = static_cast<int>(B.cols());
  if (start.coeffs.size() != K || start.information.rows() != K || start.information.cols() != K)
    throw Error("photometric identity: the start has no information matrix of the fitter's size");
  if (!views.empty())
    // The shapes are the fitter's, always the model's size: only the views are checked.
    check_views_with_cameras(model, model.neutral(), views, 0, "photometric identity");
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

  std::vector<ImageBand> bands;
  std::vector<cv::Mat> inner;
  for (const TextureView& v : views) {
    bands.push_back(band_pass(v, p.detail_sigma_px, p.shading_sigma_px));
    inner.push_back(inner_face(v, p.inner_margin_iod));
  }
  const std::vector<int32_t> triangles = visible_triangles(model);
  // Per side view, its contrast match s_k and noise sigma_k, fixed at the start so that
  // the cost keeps its scale over the iterations.
  std::vector<double> scale(S, 1.0), sigma(S, 0.0);
  std::vector<Eigen::Matrix<double, kPose, 1>> xi(S, Eigen::Matrix<double, kPose, 1>::Zero());
  const double wsd = p.rotation_sd_deg * kPi / 180, tsd = p.translation_sd_cm;

  const int max_rows = static_cast<int>(fv.size()) * S;
  Eigen::MatrixXd Jt(N, max_rows);
  Eigen::VectorXd r(max_rows);
  // One head for all views: the expressions the landmark fit gave each view, applied per
  // view, made the fit worse on the tuning heads (1.108 -> 1.211 mm in-model, 1.134 ->
  // 1.185 on Surrey heads; docs/EVALUATION.md): their noise misregisters the views.
  for (int it = 0; it < p.iterations; ++it) {
    const std::vector<float> x = fitter.shape(out.coeffs);
    const MeshView mesh{x.data(),         model.num_vertices(),
                        triangles.data(), static_cast<int>(triangles.size() / 3),
                        nullptr,          nullptr};
    const std::vector<float> normals = vertex_normals(mesh);
    std::vector<ViewSupport> support;
    for (size_t k = 0; k < views.size(); ++k) {
      support.push_back(ViewSupport::of(out.views[k], mesh));
      support.back().region &= inner[k];
    }
    auto at = [](const std::vector<float>& a, int v) {
      return Eigen::Vector3d(a[3 * v], a[3 * v + 1], a[3 * v + 2]);
    };
    const TextureView& rv = out.views[ref];
    int rows = 0;
    for (int si = 0; si < S; ++si) {
      const TextureView& sv = out.views[sides[si]];
      const ImageBand& b0 = bands[ref];
      const ImageBand& bk = bands[sides[si]];
      struct Sample {
        int j;
        float h0, g0x, g0y, hk, gkx, gky;
      };
      std::vector<Sample> samples;
      for (size_t j = 0; j < fv.size(); j += static_cast<size_t>(std::max(1, p.vertex_step))) {
        const int v = fv[j];
        const size_t k = sides[si];
        const Eigen::Vector3d X = at(x, v), n = at(normals, v);
        if (!support[ref].sees(rv, X, n, p.min_cos) || !support[k].sees(sv, X, n, p.min_cos))
          continue;
        Sample s;
        s.j = static_cast<int>(j);
        if (!b0.sample(rv.camera.project(X), s.h0, s.g0x, s.g0y)) continue;
        if (!bk.sample(sv.camera.project(X), s.hk, s.gkx, s.gky)) continue;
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
        const int v = fv[s.j];
        const Eigen::Vector3d X = at(x, v);
        const double en = (scale[si] * s.hk - s.h0) / sigma[si];
        const double a = std::abs(en);
        const double f = sw * std::sqrt(a <= p.huber_k ? 1.0 : p.huber_k / a);
        // d e / d X_c of the side view and d e / d X (model frame) of both views.
        const Eigen::Vector3d Pk = sv.camera.to_camera(X);
        const Eigen::RowVector3d gk = (scale[si] / sigma[si]) * Eigen::RowVector2d(s.gkx, s.gky) *
                                      sv.camera.projection_jacobian(Pk);
        const Eigen::RowVector3d g0 = (1.0 / sigma[si]) * Eigen::RowVector2d(s.g0x, s.g0y) *
                                      rv.camera.projection_jacobian(rv.camera.to_camera(X));
        const Eigen::RowVector3d dX = gk * sv.camera.R - g0 * rv.camera.R;
        auto col = Jt.col(rows);
        col.setZero();
        col.head(K).noalias() =
            f * (B.middleRows(3 * s.j, 3).cast<double>().transpose() * dX.transpose());
        // The side camera's motion: X_c -> X_c + w x X_c + d, so gk . (w x X_c) = w . (X_c x gk).
        col.segment<3>(K + kPose * si) = f * Pk.cross(gk.transpose());
        col.segment<3>(K + kPose * si + 3) = f * gk.transpose();
        r(rows) = f * en;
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
    A.selfadjointView<Eigen::Lower>().rankUpdate(J);
    A.triangularView<Eigen::StrictlyUpper>() = A.transpose();
    b.noalias() -= J * r.head(rows);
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
