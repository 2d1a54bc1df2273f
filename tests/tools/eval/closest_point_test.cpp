#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Geometry>

#include "core/common/error.h"
#include "tests/tools/eval/now_test_meshes.h"
#include "tools/eval/closest_point.h"

namespace headcast::eval {
namespace {

using Eigen::Vector3d;

void expect_near(const Vector3d& got, const Vector3d& want) {
  EXPECT_LT((got - want).norm(), 1e-12)
      << "got " << got.transpose() << ", want " << want.transpose();
}

TEST(ClosestPointTriangle, EachVoronoiRegionAnalytically) {
  const Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  // Corner regions.
  expect_near(closest_point_on_triangle({-1, -1, 2}, a, b, c), a);
  expect_near(closest_point_on_triangle({2, -0.5, 1}, a, b, c), b);
  expect_near(closest_point_on_triangle({-0.5, 2, 0}, a, b, c), c);
  // Edge regions: the foot of the perpendicular on ab, ac and bc.
  expect_near(closest_point_on_triangle({0.5, -1, 3}, a, b, c), {0.5, 0, 0});
  expect_near(closest_point_on_triangle({-1, 0.25, -2}, a, b, c), {0, 0.25, 0});
  expect_near(closest_point_on_triangle({1, 1, 5}, a, b, c), {0.5, 0.5, 0});
  // Face region: straight down onto the plane, from either side.
  expect_near(closest_point_on_triangle({0.2, 0.3, -4}, a, b, c), {0.2, 0.3, 0});
  expect_near(closest_point_on_triangle({0.1, 0.1, 7}, a, b, c), {0.1, 0.1, 0});
  // Points on the triangle are their own answer.
  expect_near(closest_point_on_triangle(b, a, b, c), b);
  expect_near(closest_point_on_triangle({0.5, 0.5, 0}, a, b, c), {0.5, 0.5, 0});
}

TEST(ClosestPointTriangle, DegenerateTrianglesActAsSegments) {
  const Vector3d a(0, 0, 0), b(2, 0, 0);
  // Two corners equal, and three collinear corners: the nearest point of segment ab.
  expect_near(closest_point_on_triangle({1, 3, 0}, a, a, b), {1, 0, 0});
  expect_near(closest_point_on_triangle({1, 3, 1}, a, {1, 0, 0}, b), {1, 0, 0});
  expect_near(closest_point_on_triangle({5, 1, 0}, a, {1, 0, 0}, b), b);
  expect_near(closest_point_on_triangle({5, 1, 0}, a, a, a), a);
}

// Random triangles and points: the answer lies on the triangle and no point of a dense
// barycentric grid (corners and edges included) is nearer; the grid's best is within
// its spacing of the answer.
TEST(ClosestPointTriangle, MatchesDenseSampling) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  auto rnd = [&] { return Vector3d(u(rng), u(rng), u(rng)); };
  const int n = 150;
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3d a = rnd(), b = rnd(), c = rnd(), p = 2 * rnd();
    const Vector3d q = closest_point_on_triangle(p, a, b, c);
    // On the triangle: barycentric coordinates in [0, 1], in the plane.
    const Vector3d n_hat = (b - a).cross(c - a).normalized();
    EXPECT_LT(std::abs((q - a).dot(n_hat)), 1e-12);
    const Vector3d cb = (c - b).cross(q - b), ac = (a - c).cross(q - c), ba = (b - a).cross(q - a);
    EXPECT_GE(cb.dot(n_hat), -1e-12);
    EXPECT_GE(ac.dot(n_hat), -1e-12);
    EXPECT_GE(ba.dot(n_hat), -1e-12);
    const double d = (p - q).norm();
    double grid_best = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        const Vector3d s = a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n);
        grid_best = std::min(grid_best, (p - s).norm());
      }
    }
    const double spacing = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()}) / n;
    EXPECT_LE(d, grid_best + 1e-12) << "trial " << trial;
    EXPECT_GE(d, grid_best - spacing) << "trial " << trial;
  }
}

// A closed jittered ellipsoid plus a soup of random triangles inside and around it:
// the tree's answer is the brute-force one for points far off, near and on the surface.
TEST(ClosestPointTree, EqualsBruteForceOnRandomMesh) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  TriangleMesh mesh = test::ellipsoid({40, 55, 30}, 30, 40);
  for (Vector3d& v : mesh.vertices) v += 1.5 * Vector3d(u(rng), u(rng), u(rng));
  for (int k = 0; k < 500; ++k) {
    const Vector3d centre = 70 * Vector3d(u(rng), u(rng), u(rng));
    const int base = static_cast<int>(mesh.vertices.size());
    for (int c = 0; c < 3; ++c)
      mesh.vertices.push_back(centre + 8 * Vector3d(u(rng), u(rng), u(rng)));
    mesh.triangles.push_back({base, base + 1, base + 2});
  }
  const ClosestPointTree tree(mesh);
  ASSERT_EQ(tree.num_triangles(), static_cast<int>(mesh.triangles.size()));
  std::vector<Vector3d> queries = test::sample_surface(mesh, 1000, rng);
  for (Vector3d& q : queries) q += 0.5 * Vector3d(u(rng), u(rng), u(rng));
  for (int k = 0; k < 3000; ++k) queries.push_back(120 * Vector3d(u(rng), u(rng), u(rng)));
  for (int k = 0; k < 200; ++k) queries.push_back(mesh.vertices[rng() % mesh.vertices.size()]);
  int mismatched_triangles = 0;
  for (size_t k = 0; k < queries.size(); ++k) {
    const ClosestHit want = closest_point_brute_force(mesh, queries[k]);
    const ClosestHit got = tree.closest(queries[k]);
    ASSERT_NEAR(got.distance_sq, want.distance_sq, 1e-12 * (1 + want.distance_sq)) << "query " << k;
    ASSERT_LT((got.point - want.point).norm(), 1e-9) << "query " << k;
    mismatched_triangles += got.triangle != want.triangle;
    // A hint, right or wrong, changes nothing.
    const ClosestHit hinted = tree.closest(queries[k], static_cast<int>(k % mesh.triangles.size()));
    ASSERT_NEAR(hinted.distance_sq, want.distance_sq, 1e-12 * (1 + want.distance_sq));
    ASSERT_LT((hinted.point - want.point).norm(), 1e-9) << "query " << k;
  }
  // Only exact ties (queries at shared vertices) may name another triangle of the same
  // nearest point, and the tree breaks ties towards the lower index as brute force does.
  EXPECT_EQ(mismatched_triangles, 0);
}

// The candidate lists ICP reuses: for a point moved by up to half the margin, the
// nearest of the listed triangles is the nearest of all; a point moved farther may leave
// the list behind, which is why ICP searches again then.
TEST(ClosestPointTree, CandidateListsHoldTheNearestWithinHalfTheMargin) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  TriangleMesh mesh = test::ellipsoid({40, 55, 30}, 40, 60);
  for (Vector3d& v : mesh.vertices) v += 0.8 * Vector3d(u(rng), u(rng), u(rng));
  const ClosestPointTree tree(mesh);
  const double margin = 0.4;
  std::vector<int> near;
  size_t listed = 0;
  int escaped = 0;
  std::vector<Vector3d> queries = test::sample_surface(mesh, 1500, rng);
  for (Vector3d& q : queries) q += 3 * Vector3d(u(rng), u(rng), u(rng));
  for (const Vector3d& p : queries) {
    const ClosestHit hit = tree.closest(p, -1, margin, near);
    const ClosestHit plain = closest_point_brute_force(mesh, p);
    ASSERT_EQ(hit.distance_sq, plain.distance_sq);
    ASSERT_TRUE(std::is_sorted(near.begin(), near.end()));
    ASSERT_TRUE(std::binary_search(near.begin(), near.end(), hit.triangle));
    listed += near.size();
    for (int k = 0; k < 4; ++k) {
      const Vector3d step = Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Vector3d moved = p + 0.5 * margin * (1 - 1e-9) * step;
      const ClosestHit want = closest_point_brute_force(mesh, moved);
      const ClosestHit got = tree.closest_among(moved, near);
      ASSERT_EQ(got.distance_sq, want.distance_sq);
      ASSERT_EQ(got.triangle, want.triangle);
      const Vector3d far = p + 8 * margin * step;
      escaped += tree.closest_among(far, near).distance_sq >
                 closest_point_brute_force(mesh, far).distance_sq;
    }
  }
  // The lists are short (what makes them worth keeping) and do not hold everything.
  EXPECT_LT(listed / queries.size(), 40u);
  EXPECT_GT(escaped, 0);
  EXPECT_THROW(tree.closest_among(queries[0], {static_cast<int>(mesh.triangles.size())}), Error);
  EXPECT_THROW(tree.closest(queries[0], -1, -1.0, near), Error);
}

TEST(ClosestPointTree, SingleTriangleAndDuplicates) {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}};
  const ClosestPointTree one(mesh);
  EXPECT_NEAR(one.closest({0.2, 0.2, 3}).distance_sq, 9, 1e-12);
  // Many copies of the same triangle (all centroids equal) still build and answer.
  for (int k = 0; k < 50; ++k) mesh.triangles.push_back({0, 1, 2});
  const ClosestPointTree copies(mesh);
  const ClosestHit hit = copies.closest({2, 2, 0});
  EXPECT_NEAR(hit.distance_sq, 4.5, 1e-12);
  EXPECT_EQ(hit.triangle, 0);
}

TEST(ClosestPointTree, RejectsBadMeshes) {
  TriangleMesh empty;
  empty.vertices = {{0, 0, 0}};
  EXPECT_THROW(ClosestPointTree{empty}, Error);
  TriangleMesh out_of_range;
  out_of_range.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  out_of_range.triangles = {{0, 1, 3}};
  EXPECT_THROW(ClosestPointTree{out_of_range}, Error);
  out_of_range.triangles = {{0, -1, 2}};
  EXPECT_THROW(ClosestPointTree{out_of_range}, Error);
  TriangleMesh not_finite = out_of_range;
  not_finite.triangles = {{0, 1, 2}};
  not_finite.vertices[2].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ClosestPointTree{not_finite}, Error);
  EXPECT_THROW(closest_point_brute_force(not_finite, {0, 0, 0}), Error);
}

}  // namespace
}  // namespace headcast::eval
