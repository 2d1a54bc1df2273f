#pragma once
// Analytic meshes for the closest-point and NoW-error tests.
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "tools/eval/closest_point.h"

namespace headcast::eval::test {

// Latitude-longitude ellipsoid with radii r (poles on +-z), rings x segments quads.
inline TriangleMesh ellipsoid(const Eigen::Vector3d& r, int rings, int segments) {
  TriangleMesh m;
  const double pi = std::acos(-1.0);
  m.vertices.push_back({0, 0, r.z()});
  for (int i = 1; i < rings; ++i) {
    const double theta = pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * pi * j / segments;
      m.vertices.push_back({r.x() * std::sin(theta) * std::cos(phi),
                            r.y() * std::sin(theta) * std::sin(phi), r.z() * std::cos(theta)});
    }
  }
  m.vertices.push_back({0, 0, -r.z()});
  const int south = static_cast<int>(m.vertices.size()) - 1;
  auto ring = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) {
    m.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
    m.triangles.push_back({south, ring(rings - 1, j + 1), ring(rings - 1, j)});
    for (int i = 1; i + 1 < rings; ++i) {
      m.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  }
  return m;
}

// Surface of the cube [-h, h]^3, each face an n x n grid of quads split in two.
inline TriangleMesh cube(double h, int n) {
  TriangleMesh m;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const int base = static_cast<int>(m.vertices.size());
      for (int i = 0; i <= n; ++i) {
        for (int j = 0; j <= n; ++j) {
          Eigen::Vector3d p;
          p[axis] = sign * h, p[u] = -h + 2 * h * i / n, p[v] = -h + 2 * h * j / n;
          m.vertices.push_back(p);
        }
      }
      auto id = [&](int i, int j) { return base + i * (n + 1) + j; };
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
          m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
      }
    }
  }
  return m;
}

// Uniform random points on the mesh's surface: a triangle drawn with probability
// proportional to its area, then a uniform point in it.
inline std::vector<Eigen::Vector3d> sample_surface(const TriangleMesh& m, int count,
                                                   std::mt19937& rng) {
  std::vector<double> area;
  for (const auto& t : m.triangles) {
    area.push_back(
        0.5 *
        (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).norm());
  }
  std::discrete_distribution<int> pick(area.begin(), area.end());
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < count; ++k) {
    const auto& t = m.triangles[pick(rng)];
    double a = unit(rng), b = unit(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    points.push_back(m.vertices[t[0]] + a * (m.vertices[t[1]] - m.vertices[t[0]]) +
                     b * (m.vertices[t[2]] - m.vertices[t[0]]));
  }
  return points;
}

}  // namespace headcast::eval::test
