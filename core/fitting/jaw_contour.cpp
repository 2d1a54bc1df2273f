#include "core/fitting/jaw_contour.h"

#include <cmath>

#include "core/model/face_model.h"

namespace headcast {
namespace {
constexpr int kNarrowFaceLast = 6705;  // ICT narrow face area: vertices 0..6705
// Landmark i's line: the narrow-face vertices within kLineHalfHeight of its height, on its
// side of the face, from its own vertex (the frontal silhouette, data/ict/README.md)
// inwards to kInnerFraction of its distance from the midline. A turned head's far cheek
// has its occluding contour on that line; the line stops short of the eyes and the nose,
// which are never the outermost. On the tuning heads (docs/EVALUATION.md) half heights of
// 0.15 and 0.6 cm changed the shape by at most 0.5 %, inner ends of 0.3 and 0.7 not at all.
constexpr double kLineHalfHeight = 0.3;  // cm
constexpr double kInnerFraction = 0.5;

bool is_chin(int i) { return i > 5 && i < 11; }  // iBUG 7-11: the chin's own contour
}  // namespace

JawContour::JawContour(const FaceModel& model, int modes, const std::vector<int>& expressions) {
  const std::vector<float>& x = model.neutral();
  const auto& lm = model.landmark_vertices();
  for (int i = 0; i < 17; ++i) {
    if (is_chin(i)) continue;
    const int own = lm[i];
    const double xl = x[3 * own], yl = x[3 * own + 1];
    left_[i] = xl > 0;
    line_[i].push_back(static_cast<int>(vertices_.size()));
    vertices_.push_back(own);
    for (int v = 0; v <= kNarrowFaceLast; ++v) {
      if (v == own) continue;
      const double xv = x[3 * v], yv = x[3 * v + 1];
      if (std::abs(yv - yl) > kLineHalfHeight || xv * xl <= 0) continue;
      if (std::abs(xv) > std::abs(xl) || std::abs(xv) < kInnerFraction * std::abs(xl)) continue;
      line_[i].push_back(static_cast<int>(vertices_.size()));
      vertices_.push_back(v);
    }
  }
  const int n = static_cast<int>(vertices_.size());
  auto gather = [&](const std::vector<float>& d, Eigen::MatrixXd& into, int col) {
    for (int j = 0; j < n; ++j)
      for (int a = 0; a < 3; ++a) into(3 * j + a, col) = d[3 * vertices_[j] + a];
  };
  modes = std::min(modes, model.num_identity_modes());
  basis_.resize(3 * n, modes);
  for (int k = 0; k < modes; ++k) gather(model.identity_mode(k), basis_, k);
  expression_.resize(3 * n, static_cast<Eigen::Index>(expressions.size()));
  for (size_t e = 0; e < expressions.size(); ++e)
    gather(model.expression_shape(expressions[e]), expression_, static_cast<int>(e));
  neutral_.resize(3 * n);
  for (int j = 0; j < n; ++j)
    for (int a = 0; a < 3; ++a) neutral_(3 * j + a) = x[3 * vertices_[j] + a];
}

std::vector<int> JawContour::candidates(int i) const {
  std::vector<int> out;
  if (i < 0 || i >= 17) return out;
  for (int row : line_[i]) out.push_back(vertices_[row]);
  return out;
}

Eigen::VectorXd JawContour::positions(const Eigen::VectorXd& c, const Eigen::VectorXd& w) const {
  Eigen::VectorXd p = neutral_ + basis_ * c;
  if (w.size() > 0) p += expression_ * w;
  return p;
}

int JawContour::match(int i, const HeadPose& pose, const Eigen::VectorXd& positions) const {
  if (i < 0 || i >= 17 || line_[i].empty()) return -1;
  // The side's outward direction (+x is the subject's left) in the camera frame: away
  // from the camera (+z) on the cheek turned away.
  const Eigen::Vector3d outward = pose.camera_from_model.col(0) * (left_[i] ? 1.0 : -1.0);
  if (outward.z() <= 0) return -1;
  const Eigen::Vector2d dir = outward.head<2>().normalized();
  int best = -1;
  double best_reach = -1e300;
  for (int row : line_[i]) {
    const Eigen::Vector3d P =
        pose.camera_from_model * positions.segment<3>(3 * row) + pose.translation_cm;
    const double reach = dir.dot(P.head<2>() / P.z());  // outwards, in the image
    if (reach > best_reach) {
      best_reach = reach;
      best = row;
    }
  }
  return best;
}

}  // namespace headcast
