#include "tools/eval/now_error.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "core/common/error.h"

namespace headcast::eval {
namespace {

Eigen::Matrix3Xd to_matrix(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Matrix3Xd m(3, points.size());
  for (size_t i = 0; i < points.size(); ++i) m.col(i) = points[i];
  return m;
}

// False when the points lie (nearly) on a line or coincide: the rotation about that line
// is then undetermined. Judged relative to the spread, so the unit does not matter.
bool spans_a_plane(const Eigen::Matrix3Xd& points) {
  const Eigen::Matrix3Xd centred = points.colwise() - points.rowwise().mean();
  const Eigen::Matrix3d scatter = centred * centred.transpose();
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter,
                                                                            Eigen::EigenvaluesOnly)
                                 .eigenvalues();  // ascending
  return ev[2] > 0 && ev[1] > 1e-12 * ev[2];
}

bool solve_similarity(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to, bool with_scale,
                      Similarity& out) {
  if (!spans_a_plane(from) || !spans_a_plane(to)) return false;
  const Eigen::Matrix4d t = Eigen::umeyama(from, to, with_scale);
  const Eigen::Matrix3d sr = t.topLeftCorner<3, 3>();
  out.scale = sr.col(0).norm();
  out.rotation = sr / out.scale;
  out.translation = t.topRightCorner<3, 1>();
  return std::isfinite(out.scale) && out.scale > 0 && out.rotation.allFinite();
}

// b after a: x -> b(a(x)).
Similarity compose(const Similarity& b, const Similarity& a) {
  Similarity c;
  c.scale = b.scale * a.scale;
  c.rotation = b.rotation * a.rotation;
  c.translation = b.scale * (b.rotation * a.translation) + b.translation;
  return c;
}

void check_points(const std::vector<Eigen::Vector3d>& points, const std::string& what) {
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw Error("Point " + std::to_string(i) + " of the " + what + " is not finite.");
    }
  }
}

double median(std::vector<double> v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  if (v.size() % 2 == 1) return v[mid];
  const double upper = v[mid];
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + mid));
}

// How far (tree frame, mm) a scan point may move before its candidate triangles are
// looked up again: twice the motion that closest_among stays exact for. Large enough that
// the late ICP iterations, which move points by microns, reuse almost every list; small
// enough that the lists stay a handful of triangles.
constexpr double kCandidateMargin = 0.2;

struct Matches {
  explicit Matches(Eigen::Index n)
      : near(n), anchor(3, n), triangle(n, -1), surface(3, n), distances_mm(n) {}
  std::vector<std::vector<int>> near;  // candidate triangles per scan point
  Eigen::Matrix3Xd anchor;             // where (tree frame) each list was made
  std::vector<int> triangle;           // nearest triangle, the next search's first bound
  Eigen::Matrix3Xd surface;            // closest points, tree frame
  std::vector<double> distances_mm;
  double mean = 0, sum_sq = 0;  // of distances_mm
};

// Distances of the scan points to the tree's surface under refinement g (tree frame ->
// scan frame). Queried in the tree frame: distance there times g.scale is the distance
// in the scan frame, so the tree is built once. Exact: a point that moved less than half
// the margin since its candidate list was made has its nearest triangle in that list.
void match(const ClosestPointTree& tree, const Eigen::Matrix3Xd& scan, const Similarity& g,
           Matches& m) {
  const Eigen::Matrix3d inverse_rotation = g.rotation.transpose();
  const double inverse_scale = 1.0 / g.scale;
  const double reuse_sq = std::pow(0.5 * kCandidateMargin * (1 - 1e-9), 2);
  double sum = 0, sum_sq = 0;
  for (Eigen::Index j = 0; j < scan.cols(); ++j) {
    const Eigen::Vector3d p = inverse_scale * (inverse_rotation * (scan.col(j) - g.translation));
    ClosestHit hit;
    if (!m.near[j].empty() && (p - m.anchor.col(j)).squaredNorm() <= reuse_sq) {
      hit = tree.closest_among(p, m.near[j]);
    } else {
      hit = tree.closest(p, m.triangle[j], kCandidateMargin, m.near[j]);
      m.anchor.col(j) = p;
    }
    m.triangle[j] = hit.triangle;
    m.surface.col(j) = hit.point;
    m.distances_mm[j] = g.scale * std::sqrt(hit.distance_sq);
    sum += m.distances_mm[j];
    sum_sq += m.distances_mm[j] * m.distances_mm[j];
  }
  m.mean = sum / static_cast<double>(scan.cols());
  m.sum_sq = sum_sq;
}

// One Gauss-Newton step on the scan-to-surface distances (point-to-plane ICP, Chen and
// Medioni 1992): each distance is linearised along the direction from its closest surface
// point to the scan point, and the small rotation, translation (and scale) that best
// shortens them all is solved for, about the centroid for conditioning. Near the minimum
// this converges in a few iterations where the point-to-point (Kabsch) step creeps along
// the surface for dozens. False if the step is undetermined.
bool gauss_newton_step(const Matches& m, const Eigen::Matrix3Xd& scan, const Similarity& g,
                       bool with_scale, Similarity& out) {
  const Eigen::Index n = scan.cols();
  Eigen::Matrix3Xd y(3, n);  // closest surface points, scan frame
  for (Eigen::Index j = 0; j < n; ++j) y.col(j) = g.apply(m.surface.col(j));
  const Eigen::Vector3d mu = y.rowwise().mean();
  const int k = with_scale ? 7 : 6;
  Eigen::Matrix<double, 7, 7> a = Eigen::Matrix<double, 7, 7>::Zero();
  Eigen::Matrix<double, 7, 1> b = Eigen::Matrix<double, 7, 1>::Zero();
  Eigen::Matrix<double, 7, 1> row = Eigen::Matrix<double, 7, 1>::Zero();
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Vector3d diff = scan.col(j) - y.col(j);
    const double d = diff.norm();
    // A point on the surface has no direction; it adds nothing to the linearisation.
    if (!(d > 1e-12 * (1 + mu.norm()))) continue;
    const Eigen::Vector3d normal = diff / d, u = y.col(j) - mu;
    row.head<3>() = u.cross(normal);
    row.segment<3>(3) = normal;
    row[6] = with_scale ? normal.dot(u) : 0;
    a.noalias() += row * row.transpose();
    b += d * row;
  }
  // A whisker of damping keeps directions the scan does not constrain (sliding along a
  // plane or a sphere) at zero motion instead of undetermined.
  const double trace = a.trace();
  if (!(trace > 0)) return false;
  a.diagonal().head(k).array() += 1e-9 * trace;
  if (!with_scale) a(6, 6) = 1;
  const Eigen::Matrix<double, 7, 1> x = a.ldlt().solve(b);
  if (!x.allFinite()) return false;
  const Eigen::Vector3d omega = x.head<3>();
  Similarity step;
  step.scale = 1 + x[6];
  if (!(step.scale > 0)) return false;
  const double angle = omega.norm();
  if (angle > 0) step.rotation = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
  // y -> scale * R (y - mu) + mu + t
  step.translation = mu + x.segment<3>(3) - step.scale * (step.rotation * mu);
  out = compose(step, g);
  return true;
}

}  // namespace

Similarity fit_similarity(const std::vector<Eigen::Vector3d>& from,
                          const std::vector<Eigen::Vector3d>& to, bool with_scale) {
  if (from.size() != to.size()) {
    throw Error("Landmark alignment needs corresponding points, but got " +
                std::to_string(from.size()) + " and " + std::to_string(to.size()) + ".");
  }
  if (from.size() < 3) {
    throw Error("Landmark alignment needs at least 3 point pairs, but got " +
                std::to_string(from.size()) + ".");
  }
  check_points(from, "predicted landmarks");
  check_points(to, "scan landmarks");
  Similarity s;
  if (!solve_similarity(to_matrix(from), to_matrix(to), with_scale, s)) {
    throw Error("Landmark alignment needs landmarks that are not all on one line (or one point).");
  }
  return s;
}

NowShapeError now_shape_error(const TriangleMesh& predicted,
                              const std::vector<Eigen::Vector3d>& predicted_landmarks,
                              const std::vector<Eigen::Vector3d>& scan_points,
                              const std::vector<Eigen::Vector3d>& scan_landmarks,
                              const NowOptions& options) {
  if (scan_points.empty()) throw Error("The NoW shape error needs scan points, but got none.");
  if (options.max_icp_iterations < 0 || !(options.convergence_mm >= 0)) {
    throw Error("The NoW shape error needs max_icp_iterations >= 0 and convergence_mm >= 0.");
  }
  check_points(scan_points, "scan");
  validate_mesh(predicted);

  NowShapeError result;
  result.landmark_alignment = fit_similarity(predicted_landmarks, scan_landmarks, true);
  TriangleMesh aligned = predicted;
  for (Eigen::Vector3d& v : aligned.vertices) v = result.landmark_alignment.apply(v);
  const ClosestPointTree tree(aligned);

  const Eigen::Matrix3Xd scan = to_matrix(scan_points);
  const Eigen::Index n = scan.cols();
  Matches m(n);
  Similarity g;  // ICP refinement, applied after the landmark alignment
  match(tree, scan, g, m);
  result.landmark_mean_mm = m.mean;
  Eigen::Matrix3Xd previous_surface(3, n);
  for (int it = 0; it < options.max_icp_iterations; ++it) {
    const double previous_mean = m.mean, previous_sum_sq = m.sum_sq;
    previous_surface = m.surface;
    // The Gauss-Newton step is kept only if it lowers the sum of squared distances;
    // otherwise the Kabsch (Umeyama) step on the same correspondences, which cannot
    // raise it: every iteration goes downhill on NoW's objective.
    Similarity next;
    bool improved = false;
    if (gauss_newton_step(m, scan, g, options.refine_scale, next)) {
      match(tree, scan, next, m);
      improved = m.sum_sq < previous_sum_sq;
    }
    if (!improved) {
      // Correspondences on a line (a scan far from a tiny mesh) leave the fit undetermined:
      // keep the alignment reached so far.
      if (!solve_similarity(previous_surface, scan, options.refine_scale, next)) {
        match(tree, scan, g, m);
        break;
      }
      match(tree, scan, next, m);
    }
    g = next;
    ++result.icp_iterations;
    if (std::abs(previous_mean - m.mean) < options.convergence_mm) {
      result.converged = true;
      break;
    }
  }

  result.predicted_to_scan = compose(g, result.landmark_alignment);
  result.count = static_cast<int>(n);
  result.mean_mm = m.mean;
  double var = 0;
  for (double d : m.distances_mm) var += (d - m.mean) * (d - m.mean);
  result.std_mm = std::sqrt(var / static_cast<double>(n));
  result.median_mm = median(m.distances_mm);
  result.distances_mm = std::move(m.distances_mm);
  return result;
}

std::vector<Eigen::Vector3d> now_face_crop(const std::vector<Eigen::Vector3d>& scan_points,
                                           const std::vector<Eigen::Vector3d>& scan_landmarks) {
  if (scan_landmarks.size() != kNowLandmarkIbug.size()) {
    throw Error("The NoW face crop needs the 7 NoW landmarks, but got " +
                std::to_string(scan_landmarks.size()) + ".");
  }
  check_points(scan_landmarks, "scan landmarks");
  const Eigen::Vector3d nose = scan_landmarks[4];
  const Eigen::Vector3d bridge = 0.5 * (scan_landmarks[1] + scan_landmarks[2]);
  const Eigen::Vector3d centre = nose + 0.3 * (bridge - nose);
  const double radius =
      1.4 * ((scan_landmarks[0] - scan_landmarks[3]).norm() + (bridge - nose).norm()) / 2;
  std::vector<Eigen::Vector3d> kept;
  for (const Eigen::Vector3d& p : scan_points) {
    if ((p - centre).norm() <= radius) kept.push_back(p);
  }
  return kept;
}

}  // namespace headcast::eval
