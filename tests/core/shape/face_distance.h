#pragma once
// How far apart two heads of the model's topology are over the face, as the shape tests
// measure it.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace headcast::testing {

// Mean distance between two shapes over the face (ICT narrow face area, vertices 0..6705),
// mm, after a similarity alignment of b onto a on those vertices: NoW's measure
// (docs/EVALUATION.md) aligns the same way, and one landmark camera cannot tell the head's
// size from its distance.
inline double mean_face_distance_mm(const std::vector<float>& a, const std::vector<float>& b) {
  const int n = 6706;
  Eigen::Matrix3Xd pa(3, n), pb(3, n);
  for (int v = 0; v < n; ++v) {
    pa.col(v) = Eigen::Vector3d(a[3 * v], a[3 * v + 1], a[3 * v + 2]);
    pb.col(v) = Eigen::Vector3d(b[3 * v], b[3 * v + 1], b[3 * v + 2]);
  }
  const Eigen::Matrix4d t = Eigen::umeyama(pb, pa, true);
  const Eigen::Matrix3Xd aligned =
      (t.topLeftCorner<3, 3>() * pb).colwise() + t.topRightCorner<3, 1>();
  return 10 * (aligned - pa).colwise().norm().mean();
}

}  // namespace headcast::testing
