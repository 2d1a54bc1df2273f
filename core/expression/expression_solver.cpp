#include "core/expression/expression_solver.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "core/common/error.h"
#include "core/landmarks/mesh_ict_correspondence.h"
#include "core/model/face_model.h"

namespace headcast {

namespace {

constexpr int kPose = 6;  // rotation (3, left-multiplied axis-angle) and translation (3)

// A point of the face as a fixed blend of model vertices (one vertex for a landmark).
struct SurfacePoint {
  std::array<int, 3> vertices{};
  std::array<double, 3> weights{};
};

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

}  // namespace

struct ExpressionSolver::Impl {
  ExpressionSolverParams params;
  int num_expressions = 0;
  int num_vertices = 0;
  std::vector<SurfacePoint> points;  // 68 landmarks, then the 468 mesh points (if any)
  int num_mesh = 0;
  Eigen::MatrixXd basis;             // 3 rows per point (x, y, z), one column per expression
  Eigen::MatrixXd identity;          // 3 x points: S, the identity shape at each point
  Eigen::VectorXd prior;             // per expression

  Eigen::Vector3d blend(const std::vector<float>& v, const SurfacePoint& p) const {
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) x[a] += p.weights[k] * v[3 * size_t(p.vertices[k]) + a];
    return x;
  }
};

ExpressionSolver::ExpressionSolver(const FaceModel& model, const ExpressionSolverParams& params,
                                   const MeshIctCorrespondence* mesh)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.params = params;
  m.num_expressions = model.num_expressions();
  m.num_vertices = model.num_vertices();
  for (int v : model.landmark_vertices()) m.points.push_back({{v, v, v}, {1.0, 0.0, 0.0}});
  if (mesh) {
    for (const MeshIctCorrespondence::Entry& e : mesh->entries()) m.points.push_back({e.vertices, e.weights});
    m.num_mesh = static_cast<int>(mesh->entries().size());
  }
  const int n = static_cast<int>(m.points.size());
  m.basis.resize(3 * n, m.num_expressions);
  for (int j = 0; j < m.num_expressions; ++j) {
    const std::vector<float> d = model.expression_shape(j);
    for (int i = 0; i < n; ++i) m.basis.block<3, 1>(3 * i, j) = m.blend(d, m.points[i]);
  }
  m.prior = Eigen::VectorXd::Constant(m.num_expressions, params.prior);
  for (int j = 0; j < m.num_expressions; ++j) {
    const std::string& name = model.expression_names()[j];
    if (name.rfind("eyeLook", 0) == 0 || name.rfind("cheekPuff", 0) == 0) m.prior[j] *= params.unobservable_prior_scale;
  }
  set_identity(model.neutral());
}

ExpressionSolver::~ExpressionSolver() = default;
ExpressionSolver::ExpressionSolver(ExpressionSolver&&) noexcept = default;
ExpressionSolver& ExpressionSolver::operator=(ExpressionSolver&&) noexcept = default;

int ExpressionSolver::num_expressions() const { return impl_->num_expressions; }
const ExpressionSolverParams& ExpressionSolver::params() const { return impl_->params; }

void ExpressionSolver::set_identity(const std::vector<float>& vertices_cm) {
  Impl& m = *impl_;
  if (vertices_cm.size() != 3 * size_t(m.num_vertices))
    throw Error("expression: the identity shape has " + std::to_string(vertices_cm.size()) + " values, not " +
                std::to_string(3 * m.num_vertices));
  m.identity.resize(3, static_cast<Eigen::Index>(m.points.size()));
  for (size_t i = 0; i < m.points.size(); ++i) m.identity.col(i) = m.blend(vertices_cm, m.points[i]);
}

ExpressionResult ExpressionSolver::solve(const std::array<cv::Point2f, 68>& landmarks, const HeadPose& pose,
                                         const PoseIntrinsics& k, const std::vector<cv::Point3f>& mesh468) const {
  return solve_impl(landmarks, pose, k, mesh468, true);
}

void ExpressionSolver::calibrate_neutral(const std::array<cv::Point2f, 68>& landmarks,
                                         const HeadPose& pose, const PoseIntrinsics& k,
                                         const std::vector<cv::Point3f>& mesh468) {
  Impl& m = *impl_;
  // The pose of the neutral frame, with every weight held at 0.
  const ExpressionResult neutral = solve_impl(landmarks, pose, k, mesh468, false);
  const Eigen::Matrix3d& R = neutral.pose.camera_from_model;
  const Eigen::Vector3d& t = neutral.pose.translation_cm;
  auto move_onto = [&](int point, double x, double y) {
    const Eigen::Vector3d c = R * m.identity.col(point) + t;
    // The same depth, moved in the image plane onto the detected point.
    const Eigen::Vector3d seen((x - k.cx) * c.z() / k.fx, (y - k.cy) * c.z() / k.fy, c.z());
    m.identity.col(point) = R.transpose() * (seen - t);
  };
  for (int i = 0; i < 68; ++i) move_onto(i, landmarks[i].x, landmarks[i].y);
  if (m.num_mesh > 0 && static_cast<int>(mesh468.size()) == m.num_mesh)
    for (int i = 0; i < m.num_mesh; ++i) move_onto(68 + i, mesh468[i].x, mesh468[i].y);
}

ExpressionResult ExpressionSolver::solve_impl(const std::array<cv::Point2f, 68>& landmarks,
                                              const HeadPose& pose, const PoseIntrinsics& k,
                                              const std::vector<cv::Point3f>& mesh468,
                                              bool solve_weights) const {
  const Impl& m = *impl_;
  const ExpressionSolverParams& p = m.params;
  const int ne = m.num_expressions;
  for (const cv::Point2f& q : landmarks)
    if (!std::isfinite(q.x) || !std::isfinite(q.y)) throw Error("expression: a landmark is not a finite number");
  if (!(k.fx > 0 && k.fy > 0)) throw Error("expression: the intrinsics have no focal length");
  // Eye distance: outer corners, landmarks 37 and 46.
  const double s = std::hypot(landmarks[36].x - landmarks[45].x, landmarks[36].y - landmarks[45].y);
  if (!(s > 1.0)) throw Error("expression: the eyes are less than a pixel apart");

  // The points used this frame and their weights.
  struct Obs {
    int point;
    Eigen::Vector2d x;
    double c;
  };
  std::vector<Obs> obs;
  const bool turned = std::fabs(pose.yaw_deg) > p.turned_yaw_deg;
  for (int i = 0; i < 68; ++i) {
    double c = i >= 60 ? p.inner_lip_weight : 1.0;
    if (i < 17) {
      c = i >= 6 && i <= 10 ? p.chin_weight : p.jaw_weight;
      // Yaw > 0: the nose moves to image right and the subject's left (+x, iBUG 10-17)
      // faces the camera, so the right jaw (iBUG 1-8) is on the far side.
      const bool far = pose.yaw_deg > 0 ? i < 8 : i > 8;
      if (turned && far) c = 0;
    }
    if (c > 0) obs.push_back({i, {landmarks[i].x, landmarks[i].y}, c});
  }
  if (m.num_mesh > 0 && static_cast<int>(mesh468.size()) == m.num_mesh)
    for (int i = 0; i < m.num_mesh; ++i) {
      if (!std::isfinite(mesh468[i].x) || !std::isfinite(mesh468[i].y))
        throw Error("expression: a mesh point is not a finite number");
      obs.push_back({68 + i, {mesh468[i].x, mesh468[i].y}, p.mesh_point_weight});
    }

  Eigen::Matrix3d R = pose.camera_from_model;
  Eigen::Vector3d t = pose.translation_cm;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(ne);
  const int nr = 2 * static_cast<int>(obs.size());
  Eigen::MatrixXd J(nr, kPose + ne);
  Eigen::VectorXd r(nr);

  // Residuals (and with `jac` their Jacobian) at R, t, w; rows scaled by sqrt(c) / s.
  auto evaluate = [&](bool jac) {
    for (size_t o = 0; o < obs.size(); ++o) {
      const Obs& ob = obs[o];
      const auto b = m.basis.middleRows<3>(3 * ob.point);
      const Eigen::Vector3d X = m.identity.col(ob.point) + b * w;
      const Eigen::Vector3d RX = R * X;
      const Eigen::Vector3d c = RX + t;
      if (!(c.z() > 1e-3)) throw Error("expression: the pose puts the face behind the camera");
      const double iz = 1.0 / c.z(), f = std::sqrt(ob.c) / s;
      r[2 * o] = f * (k.fx * c.x() * iz + k.cx - ob.x.x());
      r[2 * o + 1] = f * (k.fy * c.y() * iz + k.cy - ob.x.y());
      if (!jac) continue;
      Eigen::Matrix<double, 2, 3> dp;
      dp << k.fx * iz, 0, -k.fx * c.x() * iz * iz, 0, k.fy * iz, -k.fy * c.y() * iz * iz;
      dp *= f;
      J.block<2, 3>(2 * o, 0) = -dp * skew(RX);  // d(exp([dr]) RX)/d dr = -[RX]x
      J.block<2, 3>(2 * o, 3) = dp;
      J.block(2 * o, kPose, 2, ne) = (dp * R) * b;
    }
  };

  for (int pass = 0; pass < p.gauss_newton_passes; ++pass) {
    evaluate(true);
    if (p.huber > 0 && pass > 0) {  // IRLS: from the second pass, on the previous residuals
      for (size_t o = 0; o < obs.size(); ++o) {
        const double e = std::hypot(r[2 * o], r[2 * o + 1]) / std::sqrt(obs[o].c);
        if (e <= p.huber) continue;
        const double f = std::sqrt(p.huber / e);
        J.middleRows(2 * o, 2) *= f;
        r.segment<2>(2 * o) *= f;
      }
    }
    // J^T J by its lower half (symmetric): with the 468 dense points J has ~1070 rows, and
    // this product was most of a solve.
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(kPose + ne, kPose + ne);
    H.selfadjointView<Eigen::Lower>().rankUpdate(J.transpose());
    H.triangularView<Eigen::StrictlyUpper>() = H.transpose();
    const Eigen::VectorXd g = J.transpose() * r;
    Eigen::MatrixXd Hr = H.bottomRightCorner(ne, ne);
    Eigen::VectorXd gr = g.tail(ne);
    Eigen::LDLT<Eigen::Matrix<double, kPose, kPose>> pose_solve;
    if (p.refine_pose) {
      // Slight damping: a pose direction the points do not pin down stays where it is.
      const Eigen::Matrix<double, kPose, kPose> Hpp =
          H.topLeftCorner<kPose, kPose>() + 1e-6 * Eigen::Matrix<double, kPose, kPose>::Identity();
      pose_solve.compute(Hpp);
      const Eigen::MatrixXd Hpw = H.topRightCorner(kPose, ne);
      Hr -= Hpw.transpose() * pose_solve.solve(Hpw);
      gr -= Hpw.transpose() * pose_solve.solve(g.head<kPose>());
    }
    // min over 0 <= v <= 1 of 1/2 (v - w)' Hr (v - w) + gr' (v - w) + prior/2 |v|^2.
    Eigen::MatrixXd Q = Hr;
    Q.diagonal() += m.prior;
    const Eigen::VectorXd lin = gr - Hr * w;
    Eigen::VectorXd v = w;
    Eigen::VectorXd grad = Q * v + lin;
    for (int sweep = 0; solve_weights && sweep < p.coordinate_sweeps; ++sweep) {
      double moved = 0;
      for (int j = 0; j < ne; ++j) {
        if (Q(j, j) <= 0) continue;
        const double nv = std::clamp(v[j] - grad[j] / Q(j, j), 0.0, 1.0);
        const double d = nv - v[j];
        if (d == 0) continue;
        v[j] = nv;
        grad += d * Q.col(j);
        moved = std::max(moved, std::fabs(d));
      }
      if (moved < 1e-6) break;
    }
    if (p.refine_pose) {
      const Eigen::Matrix<double, kPose, 1> dpose =
          -pose_solve.solve(g.head<kPose>() + H.topRightCorner(kPose, ne) * (v - w));
      const Eigen::Vector3d dr = dpose.head<3>();
      if (dr.norm() > 0) R = Eigen::AngleAxisd(dr.norm(), dr.normalized()).toRotationMatrix() * R;
      t += dpose.tail<3>();
    }
    w = v;
  }
  evaluate(false);

  ExpressionResult out;
  out.weights.resize(ne);
  for (int j = 0; j < ne; ++j) out.weights[j] = static_cast<float>(w[j]);
  out.pose = pose;
  out.pose.camera_from_model = R;
  out.pose.translation_cm = t;
  const HeadRotation rot = head_rotation_from_matrix(frontal_camera_from_model().transpose() * R);
  out.pose.yaw_deg = rot.yaw_deg, out.pose.pitch_deg = rot.pitch_deg, out.pose.roll_deg = rot.roll_deg;
  double sum_c = 0;
  for (const Obs& ob : obs) sum_c += ob.c;
  out.rms_eye_distances = sum_c > 0 ? std::sqrt(r.squaredNorm() / sum_c) : 0;
  return out;
}

}  // namespace headcast
