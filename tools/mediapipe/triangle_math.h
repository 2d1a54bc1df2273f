#pragma once
// Small geometry the two correspondence tools share (make_ict_correspondence.cpp,
// calibrate_ict_correspondence.cpp).
#include <vector>

#include <Eigen/Core>

namespace headcast::mediapipe_tools {

// Vertex i of a V*3 float array.
inline Eigen::Vector3d vertex(const std::vector<float>& x, int i) {
  return {x[3 * i], x[3 * i + 1], x[3 * i + 2]};
}

// Barycentric weights of p (on the triangle's plane) in triangle abc.
inline Eigen::Vector3d barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d v0 = b - a, v1 = c - a, v2 = p - a;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1);
  const double d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double den = d00 * d11 - d01 * d01;
  const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  return {1 - v - w, v, w};
}

}  // namespace headcast::mediapipe_tools
