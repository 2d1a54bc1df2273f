#include "tools/eval/closest_point.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include <Eigen/Geometry>

#include "core/common/error.h"

namespace headcast::eval {
namespace {

constexpr int kLeafSize = 4;

Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double len_sq = d.squaredNorm();
  if (!(len_sq > 0)) return a;
  const double t = std::clamp((p - a).dot(d) / len_sq, 0.0, 1.0);
  return a + t * d;
}

// A zero-area triangle is a segment (or a point): Ericson's divisions would be 0/0.
Eigen::Vector3d closest_on_degenerate(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  Eigen::Vector3d best = closest_on_segment(p, a, b);
  double best_sq = (p - best).squaredNorm();
  for (const Eigen::Vector3d& q : {closest_on_segment(p, b, c), closest_on_segment(p, c, a)}) {
    const double d = (p - q).squaredNorm();
    if (d < best_sq) best = q, best_sq = d;
  }
  return best;
}

inline double box_distance_sq(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                              const Eigen::Vector3d& hi) {
  return (lo - p).cwiseMax(p - hi).cwiseMax(0.0).squaredNorm();
}

detail::PreparedTriangle prepare(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& c) {
  detail::PreparedTriangle t;
  t.a = a, t.ab = b - a, t.ac = c - a;
  t.ab_ab = t.ab.dot(t.ab), t.ab_ac = t.ab.dot(t.ac), t.ac_ac = t.ac.dot(t.ac);
  t.flat = !(t.ab.cross(t.ac).squaredNorm() > 0);
  return t;
}

// Ericson's tests with b - a and c - a dotted once up front: the dot products with
// p - b and p - c follow from those with p - a, which makes a query cost two dot
// products per triangle until the region is known.
inline Eigen::Vector3d closest_on(const detail::PreparedTriangle& t, const Eigen::Vector3d& p) {
  if (t.flat) return closest_on_degenerate(p, t.a, t.a + t.ab, t.a + t.ac);
  // Corner regions, then edge regions, then the face.
  const Eigen::Vector3d ap = p - t.a;
  const double d1 = t.ab.dot(ap), d2 = t.ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return t.a;
  const double d3 = d1 - t.ab_ab, d4 = d2 - t.ab_ac;  // (b - a) and (c - a) dot (p - b)
  if (d3 >= 0 && d4 <= d3) return t.a + t.ab;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return t.a + (d1 / (d1 - d3)) * t.ab;
  const double d5 = d1 - t.ab_ac, d6 = d2 - t.ac_ac;  // (b - a) and (c - a) dot (p - c)
  if (d6 >= 0 && d5 <= d6) return t.a + t.ac;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return t.a + (d2 / (d2 - d6)) * t.ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const Eigen::Vector3d b = t.a + t.ab;
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (t.a + t.ac - b);
  }
  // Inside the face: the projection onto the plane.
  const double sum = va + vb + vc;
  if (!(sum > 0)) return closest_on_degenerate(p, t.a, t.a + t.ab, t.a + t.ac);  // a sliver
  return t.a + (vb / sum) * t.ab + (vc / sum) * t.ac;
}

}  // namespace

void validate_mesh(const TriangleMesh& mesh) {
  if (mesh.triangles.empty()) throw Error("The mesh for closest-point queries has no triangles.");
  const int n = static_cast<int>(mesh.vertices.size());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int v : mesh.triangles[t]) {
      if (v < 0 || v >= n) {
        throw Error("Triangle " + std::to_string(t) + " uses vertex " + std::to_string(v) +
                    ", but the mesh has " + std::to_string(n) + " vertices.");
      }
      if (!mesh.vertices[v].allFinite()) {
        throw Error("Vertex " + std::to_string(v) + " of the mesh is not a finite point.");
      }
    }
  }
}

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return closest_on(prepare(a, b, c), p);
}

ClosestHit closest_point_brute_force(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  validate_mesh(mesh);
  ClosestHit best;
  best.distance_sq = std::numeric_limits<double>::infinity();
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d q = closest_point_on_triangle(
        p, mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]]);
    const double d = (p - q).squaredNorm();
    if (d < best.distance_sq) best = {q, d, static_cast<int>(t)};
  }
  return best;
}

ClosestPointTree::ClosestPointTree(const TriangleMesh& mesh) {
  validate_mesh(mesh);
  const int n = static_cast<int>(mesh.triangles.size());
  original_.resize(n);
  std::iota(original_.begin(), original_.end(), 0);
  std::vector<Eigen::Vector3d> centroids(n);
  for (int t = 0; t < n; ++t) {
    const auto& tri = mesh.triangles[t];
    centroids[t] = (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0;
  }
  nodes_.reserve(2 * (n / kLeafSize + 1));
  build(0, n, centroids);
  prepared_.resize(n), tree_index_.resize(n);
  for (int i = 0; i < n; ++i) {
    const auto& tri = mesh.triangles[original_[i]];
    prepared_[i] = prepare(mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]]);
    tree_index_[original_[i]] = i;
  }
  // Boxes from the corners, bottom-up (children come after their parent in nodes_).
  for (int k = static_cast<int>(nodes_.size()) - 1; k >= 0; --k) {
    Node& node = nodes_[k];
    if (node.count > 0) {
      node.lo = node.hi = prepared_[node.first].a;
      for (int i = node.first; i < node.first + node.count; ++i) {
        const detail::PreparedTriangle& t = prepared_[i];
        const Eigen::Vector3d corners[3] = {t.a, t.a + t.ab, t.a + t.ac};
        for (const Eigen::Vector3d& v : corners) {
          node.lo = node.lo.cwiseMin(v), node.hi = node.hi.cwiseMax(v);
        }
      }
    } else {
      const Node &l = nodes_[k + 1], &r = nodes_[node.right];
      node.lo = l.lo.cwiseMin(r.lo), node.hi = l.hi.cwiseMax(r.hi);
    }
  }
}

int ClosestPointTree::build(int first, int count, std::vector<Eigen::Vector3d>& centroids) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  if (count <= kLeafSize) {
    nodes_[index].first = first, nodes_[index].count = count;
    return index;
  }
  Eigen::Vector3d lo = centroids[original_[first]], hi = lo;
  for (int i = first; i < first + count; ++i) {
    lo = lo.cwiseMin(centroids[original_[i]]), hi = hi.cwiseMax(centroids[original_[i]]);
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  // Median split: halves of equal size keep the depth at log2(n) whatever the geometry.
  const int half = count / 2;
  auto begin = original_.begin() + first;
  std::nth_element(begin, begin + half, begin + count,
                   [&](int x, int y) { return centroids[x][axis] < centroids[y][axis]; });
  build(first, half, centroids);
  const int right = build(first + half, count - half, centroids);
  nodes_[index].right = right;
  return index;
}

void ClosestPointTree::search(const Eigen::Vector3d& p, ClosestHit& best, double margin,
                              std::vector<Candidate>* near) const {
  // Subtrees farther than this cannot hold the nearest triangle (margin 0) or one within
  // margin of it.
  auto bound_of = [margin](double best_sq) {
    if (margin == 0) return best_sq;
    const double r = std::sqrt(best_sq) + margin;
    return r * r;
  };
  double bound = bound_of(best.distance_sq);
  // Depth is at most log2(triangles) + 1 and each level pushes at most one pending
  // sibling, so a small fixed stack suffices.
  struct Entry {
    int node;
    double distance_sq;
  };
  Entry stack[128];
  int top = 0;
  stack[top++] = {0, box_distance_sq(p, nodes_[0].lo, nodes_[0].hi)};
  while (top > 0) {
    const Entry e = stack[--top];
    if (e.distance_sq > bound) continue;
    const Node& node = nodes_[e.node];
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const Eigen::Vector3d q = closest_on(prepared_[i], p);
        const double d = (p - q).squaredNorm();
        if (d < best.distance_sq || (d == best.distance_sq && original_[i] < best.triangle)) {
          best = {q, d, original_[i]};
          bound = bound_of(d);
        }
        if (near && d <= bound) near->push_back({original_[i], d});
      }
      continue;
    }
    Entry l{e.node + 1, 0}, r{node.right, 0};
    l.distance_sq = box_distance_sq(p, nodes_[l.node].lo, nodes_[l.node].hi);
    r.distance_sq = box_distance_sq(p, nodes_[r.node].lo, nodes_[r.node].hi);
    if (l.distance_sq > r.distance_sq) std::swap(l, r);  // nearer child is popped first
    if (r.distance_sq <= bound) stack[top++] = r;
    if (l.distance_sq <= bound) stack[top++] = l;
  }
}

ClosestHit ClosestPointTree::seed(const Eigen::Vector3d& p, int hint_triangle) const {
  ClosestHit best;
  best.distance_sq = std::numeric_limits<double>::infinity();
  if (hint_triangle >= 0 && hint_triangle < num_triangles()) {
    best.point = closest_on(prepared_[tree_index_[hint_triangle]], p);
    best.distance_sq = (p - best.point).squaredNorm();
    best.triangle = hint_triangle;
  }
  return best;
}

ClosestHit ClosestPointTree::closest(const Eigen::Vector3d& p) const { return closest(p, -1); }

ClosestHit ClosestPointTree::closest(const Eigen::Vector3d& p, int hint_triangle) const {
  ClosestHit best = seed(p, hint_triangle);
  search(p, best, 0, nullptr);
  return best;
}

ClosestHit ClosestPointTree::closest(const Eigen::Vector3d& p, int hint_triangle, double margin,
                                     std::vector<int>& near_triangles) const {
  if (!(margin >= 0) || !std::isfinite(margin)) {
    throw Error("The closest-point margin must be a finite distance >= 0.");
  }
  ClosestHit best = seed(p, hint_triangle);
  std::vector<Candidate> found;
  if (best.triangle >= 0) found.push_back({best.triangle, best.distance_sq});
  search(p, best, margin, &found);
  // Candidates were kept against the bound at the time; keep those within margin of the
  // final nearest distance, each triangle once.
  const double r = std::sqrt(best.distance_sq) + margin, bound = r * r;
  near_triangles.clear();
  for (const Candidate& c : found) {
    if (c.distance_sq <= bound) near_triangles.push_back(c.triangle);
  }
  std::sort(near_triangles.begin(), near_triangles.end());
  near_triangles.erase(std::unique(near_triangles.begin(), near_triangles.end()),
                       near_triangles.end());
  return best;
}

ClosestHit ClosestPointTree::closest_among(const Eigen::Vector3d& p,
                                           const std::vector<int>& triangles) const {
  ClosestHit best;
  best.distance_sq = std::numeric_limits<double>::infinity();
  for (int t : triangles) {
    if (t < 0 || t >= num_triangles()) {
      throw Error("Triangle " + std::to_string(t) + " is not one of the tree's " +
                  std::to_string(num_triangles()) + ".");
    }
    const Eigen::Vector3d q = closest_on(prepared_[tree_index_[t]], p);
    const double d = (p - q).squaredNorm();
    if (d < best.distance_sq || (d == best.distance_sq && t < best.triangle)) best = {q, d, t};
  }
  return best;
}

}  // namespace headcast::eval
