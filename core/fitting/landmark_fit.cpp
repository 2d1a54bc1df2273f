#include "core/fitting/landmark_fit.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/common/error.h"
#include "core/landmarks/dense_head_pose.h"
#include "core/model/face_model.h"

namespace headcast {
namespace {
constexpr int kNarrowFaceLast = 6705;  // ICT narrow face area: vertices 0..6705
// A view turned this far from frontal has a jaw contour that follows the silhouette, not
// fixed vertices (LandmarkFitParams::turned_jaw; the face oval of the 468 points likewise).
constexpr double kOutlineYawDeg = 15;

// The expressions the fit solves per view: the large ones a person in a booth shows (a
// smile, an open mouth, a blink, a pout). With all 53 free (gaze and cheekPuff excepted)
// the leak test's smile left 0.18 mm in the identity, but on the evaluation's tuning heads
// the shape got worse (robust-fit -3.3 % -> +1.3 % against the mean head, in-model): the
// small expressions (eyeWide, eyeSquint, mouthStretch, ...) explain identity as well as
// expression, and took it. With these seven (and the gate of ShapeMethodParams): 0.27 mm,
// and -4.0 % / -11.6 % (hybrid; -3.3 / -11.1 % without expressions; docs/EVALUATION.md).
bool fitted_expression(const std::string& name) {
  for (const char* n : {"jawOpen", "mouthSmile_L", "mouthSmile_R", "eyeBlink_L", "eyeBlink_R",
                        "mouthPucker", "mouthFunnel"})
    if (name == n) return true;
  return false;
}

// Projected coordinate descent for min_x 0.5 x'Ax - b'x with lo <= x <= hi (A symmetric
// positive definite): exact for a convex box QP once converged; `sweeps` passes.
void box_qp(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::VectorXd& lo,
            const Eigen::VectorXd& hi, Eigen::VectorXd& x, int sweeps) {
  Eigen::VectorXd g = A * x - b;  // gradient
  for (int s = 0; s < sweeps; ++s)
    for (int j = 0; j < x.size(); ++j) {
      if (A(j, j) <= 0) continue;
      const double next = std::clamp(x[j] - g[j] / A(j, j), lo[j], hi[j]);
      const double d = next - x[j];
      if (d == 0) continue;
      x[j] = next;
      g += d * A.col(j);
    }
}

// A jaw landmark's model point in one view: its fixed vertex (row < 0) or the contour
// candidate `row` (JawContour::match).
struct JawMatch {
  int i;
  int row;
};

std::vector<Eigen::Vector3d> points_of(const Eigen::VectorXd& xyz) {
  std::vector<Eigen::Vector3d> out(xyz.size() / 3);
  for (size_t i = 0; i < out.size(); ++i) out[i] = xyz.segment<3>(3 * i);
  return out;
}
}  // namespace

std::array<double, 68> dlib_point_scale() {
  std::array<double, 68> s;
  for (int i = 0; i < 68; ++i) {
    if (i < 17)
      s[i] = 1.3;  // jaw
    else if (i < 27)
      s[i] = 2.0;  // brows
    else if (i < 36)
      s[i] = 1.25;  // nose
    else if (i < 48)
      s[i] = 1.0;  // eyes
    else
      s[i] = 1.4;  // mouth
  }
  return s;
}

LandmarkFitter::LandmarkFitter(const FaceModel& model, int modes)
    : model_(model), modes_(std::min(modes, model.num_identity_modes())) {
  const auto& lm = model.landmark_vertices();
  landmark_basis_.resize(68 * 3, modes_);
  landmark_neutral_.resize(68 * 3);
  for (int v = 0; v <= kNarrowFaceLast; ++v) face_vertices_.push_back(v);
  face_basis_.resize(static_cast<Eigen::Index>(face_vertices_.size()) * 3, modes_);
  for (int k = 0; k < modes_; ++k) {
    const std::vector<float> d = model.identity_mode(k);
    for (int i = 0; i < 68; ++i)
      for (int a = 0; a < 3; ++a) landmark_basis_(3 * i + a, k) = d[3 * lm[i] + a];
    for (size_t j = 0; j < face_vertices_.size(); ++j)
      for (int a = 0; a < 3; ++a) face_basis_(3 * j + a, k) = d[3 * face_vertices_[j] + a];
  }
  for (int i = 0; i < 68; ++i)
    for (int a = 0; a < 3; ++a) landmark_neutral_(3 * i + a) = model.neutral()[3 * lm[i] + a];
  for (int j = 0; j < model.num_expressions(); ++j)
    if (fitted_expression(model.expression_names()[j])) fitted_expressions_.push_back(j);
  const int E = static_cast<int>(fitted_expressions_.size());
  landmark_expression_.resize(68 * 3, E);
  for (int e = 0; e < E; ++e) {
    const std::vector<float> d = model.expression_shape(fitted_expressions_[e]);
    for (int i = 0; i < 68; ++i)
      for (int a = 0; a < 3; ++a) landmark_expression_(3 * i + a, e) = d[3 * lm[i] + a];
  }
  jaw_contour_ = JawContour(model, modes_, fitted_expressions_);
  Eigen::MatrixXd normal = (face_basis_.transpose() * face_basis_).cast<double>();
  normal.diagonal().array() += 1e-3 * normal.diagonal().mean();
  face_normal_.compute(normal);
}

std::vector<int> LandmarkFitter::jaw_contour_candidates(int i) const {
  return jaw_contour_.candidates(i);
}

void LandmarkFitter::use_dense_points(const MeshIctCorrespondence& table) {
  const auto& entries = table.entries();
  if (entries.size() != 468)
    throw Error("landmark fit: the dense correspondence table needs 468 entries");
  const int V = static_cast<int>(model_.neutral().size() / 3);
  for (const auto& e : entries)
    for (int v : e.vertices)
      if (v < 0 || v >= V)
        throw Error("landmark fit: the dense correspondence table names vertex " +
                    std::to_string(v) + ", beyond the model's " + std::to_string(V));
  dense_basis_ = Eigen::MatrixXd::Zero(468 * 3, modes_);
  dense_neutral_ = Eigen::VectorXd::Zero(468 * 3);
  for (int k = 0; k < modes_; ++k) {
    const std::vector<float> d = model_.identity_mode(k);
    for (int i = 0; i < 468; ++i)
      for (int j = 0; j < 3; ++j)
        for (int a = 0; a < 3; ++a)
          dense_basis_(3 * i + a, k) += entries[i].weights[j] * d[3 * entries[i].vertices[j] + a];
  }
  for (int i = 0; i < 468; ++i)
    for (int j = 0; j < 3; ++j)
      for (int a = 0; a < 3; ++a)
        dense_neutral_(3 * i + a) +=
            entries[i].weights[j] * model_.neutral()[3 * entries[i].vertices[j] + a];
  const int E = static_cast<int>(fitted_expressions_.size());
  dense_expression_ = Eigen::MatrixXd::Zero(468 * 3, E);
  for (int e = 0; e < E; ++e) {
    const std::vector<float> d = model_.expression_shape(fitted_expressions_[e]);
    for (int i = 0; i < 468; ++i)
      for (int j = 0; j < 3; ++j)
        for (int a = 0; a < 3; ++a)
          dense_expression_(3 * i + a, e) +=
              entries[i].weights[j] * d[3 * entries[i].vertices[j] + a];
  }
}

std::vector<float> LandmarkFitter::shape(const Eigen::VectorXd& c) const {
  return add_identity(model_.neutral(), c);
}

std::vector<float> LandmarkFitter::add_identity(std::vector<float> x,
                                                const Eigen::VectorXd& dc) const {
  std::vector<float> coeffs(dc.size());
  for (int k = 0; k < dc.size(); ++k) coeffs[k] = static_cast<float>(dc[k]);
  model_.add_identity(coeffs, x);
  return x;
}

Eigen::VectorXd LandmarkFitter::project_shape(const std::vector<float>& x) const {
  Eigen::VectorXf d(face_basis_.rows());
  for (size_t j = 0; j < face_vertices_.size(); ++j)
    for (int a = 0; a < 3; ++a)
      d(3 * j + a) = x[3 * face_vertices_[j] + a] - model_.neutral()[3 * face_vertices_[j] + a];
  return face_normal_.solve((face_basis_.transpose() * d).cast<double>());
}

LandmarkFitResult LandmarkFitter::fit(const std::vector<FaceView>& views,
                                      const LandmarkFitParams& p,
                                      const Eigen::VectorXd& c0_in) const {
  if (views.empty()) throw Error("landmark fit: no views");
  const int K = modes_;
  const int E = static_cast<int>(landmark_expression_.cols());
  const bool expressions = p.expression_prior_sd > 0;
  const Eigen::VectorXd c0 = c0_in.size() == K ? c0_in : Eigen::VectorXd::Zero(K);
  LandmarkFitResult res;
  res.coeffs = c0;
  res.poses.resize(views.size());
  std::vector<Eigen::VectorXd> w(views.size(), Eigen::VectorXd::Zero(E));
  const Eigen::VectorXd w_hi = Eigen::VectorXd::Ones(E);  // each weight in [0, 1]
  const double w_prior = 1.0 / (p.prior_sd * p.prior_sd);
  const double w_expression =
      expressions ? 1.0 / (p.expression_prior_sd * p.expression_prior_sd) : 0;
  // Phases: 0 the identity alone (every weight at 0), 1 each view's weights for that
  // identity, 2 both. The identity takes what all views agree on first; the weights then
  // explain what one view shows and the others do not.
  std::vector<int> phase_of(p.iterations, 0);
  if (expressions) {
    for (int i = 0; i < 3; ++i) phase_of.push_back(1);
    for (int i = 0; i < p.iterations; ++i) phase_of.push_back(2);
  }
  // Views whose weights stay at 0: all in phase 0; in phase 2 those whose largest weight
  // in phase 1 stayed below expression_gate.
  std::vector<bool> neutral(views.size(), true);
  // One view's weighted Jacobians (transposed: a column per residual) and residuals, for
  // the most points a view can have (468 dense, or 68 with the jaw).
  const int max_rows = 2 * std::max(468, 68);
  Eigen::MatrixXd Jc(K, max_rows), Je(E, max_rows);
  Eigen::VectorXd rj(max_rows);
  for (size_t it = 0; it < phase_of.size(); ++it) {
    const int phase = phase_of[it];
    if (phase == 1 && phase_of[it - 1] == 0) neutral.assign(views.size(), false);
    if (phase == 2 && phase_of[it - 1] == 1)
      for (size_t v = 0; v < views.size(); ++v)
        if (w[v].maxCoeff() < p.expression_gate) {
          neutral[v] = true;
          w[v].setZero();
        }
    Eigen::MatrixXd A = Eigen::MatrixXd::Identity(K, K) * w_prior;
    Eigen::VectorXd b = -w_prior * (res.coeffs - c0);
    double sq = 0;
    int n = 0;
    for (size_t v = 0; v < views.size(); ++v) {
      const FaceView& view = views[v];
      const Landmarks2d& points = view.landmarks.points;
      const bool dense =
          p.dense_sigma_iod > 0 && has_dense_points() && view.landmarks.mesh468.size() == 468;
      Eigen::VectorXd x68 = landmark_neutral_ + landmark_basis_ * res.coeffs;
      if (expressions) x68 += landmark_expression_ * w[v];
      const std::vector<Eigen::Vector3d> obj68 = points_of(x68);
      std::vector<Eigen::Vector3d> obj468;
      if (dense) {
        Eigen::VectorXd x468 = dense_neutral_ + dense_basis_ * res.coeffs;
        if (expressions) x468 += dense_expression_ * w[v];
        obj468 = points_of(x468);
      }
      // The 68 points' jaw: fixed vertices near frontal; in a turned view what
      // p.turned_jaw says, matched at the view's pose (the candidates' positions, xc, are
      // computed only then).
      Eigen::VectorXd xc;
      auto match_jaw = [&](const HeadPose& pose) {
        std::vector<JawMatch> out;
        const bool turned = std::abs(pose.yaw_deg) >= kOutlineYawDeg;
        if (turned && (p.turned_jaw == LandmarkFitParams::TurnedJaw::kDrop ||
                       !view.landmarks.jaw_follows_outline))
          return out;
        if (turned) xc = jaw_contour_.positions(res.coeffs, expressions ? w[v] : Eigen::VectorXd());
        for (int i = 0; i < 17; ++i)
          out.push_back({i, turned ? jaw_contour_.match(i, pose, xc) : -1});
        return out;
      };
      // The pose from the 468 points where there are any (better than the 68's on every
      // axis, docs/EVALUATION.md), else from the 68.
      const HeadPose* guess = it > 0 ? &res.poses[v] : nullptr;
      std::vector<JawMatch> jaw;
      if (dense) {
        res.poses[v] =
            estimate_head_pose_dense(view.landmarks.mesh468, obj468, view.intrinsics, guess);
      } else {
        // The pose from all 68 at their fixed vertices: on the tuning heads the turned
        // views' yaw was better so (hybrid, in-model: MAE 1.5 against 3.2 deg with the
        // contour matches, 1.9 without the jaw), and the matches are made for that pose.
        const std::vector<cv::Point2f> img(points.begin(), points.end());
        res.poses[v] = solve_head_pose(img, obj68, view.intrinsics, guess);
        jaw = match_jaw(res.poses[v]);
      }
      const Eigen::Matrix3d& R = res.poses[v].camera_from_model;
      const Eigen::Vector3d& t = res.poses[v].translation_cm;
      const PoseIntrinsics& k = view.intrinsics;
      // This view's normal equations in (dc, dw): A_cc is summed into A; the rest is the
      // view's own.
      Eigen::MatrixXd A_cw, A_ww;
      Eigen::VectorXd b_w;
      // Only what this phase solves is accumulated: the identity's normal equations (all
      // but phase 1), this view's weights' (phases 1 and 2, unless the view is neutral) and
      // their coupling (both at once).
      const bool identity_step = phase != 1;
      const bool weight_step = expressions && !neutral[v];
      if (weight_step) {
        A_cw = Eigen::MatrixXd::Zero(K, E);
        A_ww = Eigen::MatrixXd::Identity(E, E) * w_expression;
        b_w = -w_expression * w[v];
      }
      // In a turned view the jaw contour (and the face oval) follows the silhouette, not
      // fixed vertices: those points count only in views within 15 degrees of frontal.
      const bool use_outline = std::abs(res.poses[v].yaw_deg) < kOutlineYawDeg;
      const double iod = cv::norm(points[36] - points[45]);
      // Each point's weighted Jacobian rows go into the view's columns of Jc (identity) and
      // Je (expression), transposed so that a point writes contiguous memory; the normal
      // equations are then one symmetric rank update per view instead of one per point
      // (the same sums in another order; the fits about 2x faster, docs/PERFORMANCE.md).
      int rows = 0;
      auto add = [&](const Eigen::Vector3d& X, const cv::Point2f& observed,
                     const Eigen::MatrixXd& basis, const Eigen::MatrixXd& expression_basis, int i,
                     double sd) {
        const Eigen::Vector3d P = R * X + t;
        const double iz = 1.0 / P.z();
        const Eigen::Vector2d proj(k.fx * P.x() * iz + k.cx, k.fy * P.y() * iz + k.cy);
        const Eigen::Vector2d r(observed.x - proj.x(), observed.y - proj.y());
        double w_data = 1.0 / (sd * sd);
        if (p.huber_k > 0 && r.norm() > p.huber_k * sd) w_data *= p.huber_k * sd / r.norm();
        const double s = std::sqrt(w_data);
        Eigen::Matrix<double, 2, 3> dproj;
        dproj << k.fx * iz, 0, -k.fx * P.x() * iz * iz, 0, k.fy * iz, -k.fy * P.y() * iz * iz;
        const Eigen::Matrix<double, 3, 2> dRt = s * (dproj * R).transpose();
        if (identity_step)
          Jc.middleCols(rows, 2).noalias() = basis.middleRows(3 * i, 3).transpose() * dRt;
        if (weight_step)
          Je.middleCols(rows, 2).noalias() =
              expression_basis.middleRows(3 * i, 3).transpose() * dRt;
        rj.segment<2>(rows) = s * r;
        rows += 2;
        sq += r.squaredNorm();
        ++n;
      };
      if (!dense) {
        const double sigma = p.sigma_iod > 0 ? p.sigma_iod * iod : p.sigma_px;
        for (int i = 17; i < 68; ++i)
          add(obj68[i], points[i], landmark_basis_, landmark_expression_, i,
              sigma * p.point_scale[i]);
        for (const JawMatch& m : jaw) {
          const double sd = sigma * p.point_scale[m.i];
          if (m.row < 0)
            add(obj68[m.i], points[m.i], landmark_basis_, landmark_expression_, m.i, sd);
          else
            add(xc.segment<3>(3 * m.row), points[m.i], jaw_contour_.basis(),
                jaw_contour_.expression_basis(), m.row, sd * p.contour_scale);
        }
      }
      if (dense) {
        for (int i = 0; i < 468; ++i) {
          if (!use_outline && is_face_oval_point(i)) continue;
          const cv::Point3f& m = view.landmarks.mesh468[i];
          add(obj468[i], cv::Point2f(m.x, m.y), dense_basis_, dense_expression_, i,
              p.dense_sigma_iod * iod);
        }
      }
      const auto jc = Jc.leftCols(rows);
      const auto je = Je.leftCols(rows);
      const auto rr = rj.head(rows);
      if (identity_step) {
        A.selfadjointView<Eigen::Lower>().rankUpdate(jc);  // the solve reads the lower half
        b.noalias() += jc * rr;
      }
      if (weight_step) {
        if (identity_step) A_cw.noalias() += jc * je.transpose();
        A_ww.noalias() += je * je.transpose();
        b_w.noalias() += je * rr;
        // The view's weights for the current identity, then the identity's right-hand side
        // with that change of the weights taken out.
        Eigen::VectorXd dw = Eigen::VectorXd::Zero(E);
        box_qp(A_ww, b_w, -w[v], w_hi - w[v], dw, 30);
        w[v] += dw;
        if (identity_step) b.noalias() -= A_cw * dw;
      }
    }
    res.rms_px = std::sqrt(sq / std::max(n, 1));
    if (phase != 1) res.coeffs += A.ldlt().solve(b);
    // The last step always solves the identity (phases end with 0 or 2).
    if (it + 1 == phase_of.size()) res.information = A.selfadjointView<Eigen::Lower>();
  }
  if (expressions)
    for (const Eigen::VectorXd& wv : w) {
      std::vector<float> f(model_.num_expressions(), 0.f);
      for (int e = 0; e < E; ++e) f[fitted_expressions_[e]] = static_cast<float>(wv[e]);
      res.expressions.push_back(std::move(f));
    }
  return res;
}

LandmarkFitter make_landmark_fitter(const FaceModel& model) {
  LandmarkFitter f(model);
  f.use_dense_points(MeshIctCorrespondence::load());
  return f;
}

}  // namespace headcast
