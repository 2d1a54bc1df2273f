#pragma once
// Exact closest points on a triangle mesh's surface, for the scan-to-mesh distance of the
// NoW-style shape error (tools/eval/now_error.h): each scan point's distance is to the
// nearest point on any triangle (face, edge or corner), not to the nearest vertex, so a
// coarse mesh is not penalised for where its vertices happen to lie.
#include <array>
#include <vector>

#include <Eigen/Core>

namespace headcast::eval {

// Triangles over shared vertices (any unit; the evaluation uses millimetres).
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
};

// Throws headcast::Error for a mesh without triangles, a corner index outside
// [0, vertices.size()) or a non-finite vertex used by a triangle.
void validate_mesh(const TriangleMesh& mesh);

// The point of triangle abc nearest to p, by Ericson's Voronoi-region method ("Real-Time
// Collision Detection", 2005, 5.1.5): the answer is a corner, a point on an edge or the
// projection onto the face, whichever region p lies in. A degenerate (zero-area)
// triangle falls back to its nearest edge point.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

namespace detail {
// A triangle as a corner and two edge vectors with their dot products, the form the
// queries use. closest_point_on_triangle goes through it too, so brute force and the tree
// do the same arithmetic.
struct PreparedTriangle {
  Eigen::Vector3d a, ab, ac;
  double ab_ab = 0, ab_ac = 0, ac_ac = 0;
  bool flat = false;  // zero area
};
}  // namespace detail

struct ClosestHit {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double distance_sq = 0;
  int triangle = -1;  // index into TriangleMesh::triangles
};

// Reference answer: every triangle tried (first minimum wins).
ClosestHit closest_point_brute_force(const TriangleMesh& mesh, const Eigen::Vector3d& p);

// Bounding-volume hierarchy over the triangles (axis-aligned boxes, median split on the
// longest axis, up to 4 triangles a leaf) with a branch-and-bound nearest query: nearer
// child first, a subtree skipped only when its box is farther than the best triangle so
// far. The result is the brute-force minimum (up to rounding in the last bit; ties between
// triangles sharing the nearest point may pick a different index). The tree copies the
// corners, so the mesh may go away.
class ClosestPointTree {
 public:
  explicit ClosestPointTree(const TriangleMesh& mesh);  // validates the mesh

  ClosestHit closest(const Eigen::Vector3d& p) const;
  // Same answer, searched with the distance to hint_triangle as the starting bound: in ICP
  // the previous iteration's match is usually still (nearly) the nearest, which prunes
  // almost the whole tree. A hint outside [0, num_triangles()) is ignored.
  ClosestHit closest(const Eigen::Vector3d& p, int hint_triangle) const;

  // The nearest hit, and in near_triangles (sorted mesh indices) every triangle whose
  // distance to p is at most the nearest distance + margin. For any point p2 with
  // |p2 - p| <= margin / 2 the nearest triangle is among them (a triangle left out is
  // farther than nearest + margin - margin / 2 from p2, the kept nearest one at most
  // nearest + margin / 2), so closest_among(p2, near_triangles) is exactly closest(p2):
  // ICP's points move little between iterations and skip the tree that way.
  ClosestHit closest(const Eigen::Vector3d& p, int hint_triangle, double margin,
                     std::vector<int>& near_triangles) const;
  // The nearest of the listed triangles (mesh indices; throws headcast::Error for one out
  // of range). Ties go to the lower index, as in the other queries.
  ClosestHit closest_among(const Eigen::Vector3d& p, const std::vector<int>& triangles) const;

  int num_triangles() const { return static_cast<int>(original_.size()); }

 private:
  struct Node {
    Eigen::Vector3d lo, hi;
    int first = 0, count = 0;  // leaf: triangles [first, first + count) of the tree order
    int right = -1;            // inner node: left child is the next node, right child here
  };
  int build(int first, int count, std::vector<Eigen::Vector3d>& centroids);
  struct Candidate {
    int triangle;
    double distance_sq;
  };
  ClosestHit seed(const Eigen::Vector3d& p, int hint_triangle) const;
  void search(const Eigen::Vector3d& p, ClosestHit& best, double margin,
              std::vector<Candidate>* near) const;

  std::vector<Node> nodes_;
  std::vector<detail::PreparedTriangle> prepared_;  // triangles in tree order
  std::vector<int> original_;                       // tree order -> mesh triangle index
  std::vector<int> tree_index_;                     // mesh triangle index -> tree order
};

}  // namespace headcast::eval
