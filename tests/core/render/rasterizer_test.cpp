#include "core/render/rasterizer.h"

#include <gtest/gtest.h>

#include <cmath>

namespace headcast {
namespace {

// A unit square in the z = 0 plane facing +z (towards a frontal camera), CCW from +z.
struct Quad {
  std::vector<float> v{-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
  std::vector<int32_t> t{0, 1, 2, 0, 2, 3};
  std::vector<float> uv{0, 0, 1, 0, 1, 1, 0, 1};
  MeshView view() const { return {v.data(), 4, t.data(), 2, uv.data(), t.data()}; }
};

TEST(Rasterizer, DrawsAFrontFacingQuadWhereTheCameraProjectsIt) {
  Quad q;
  const Camera cam = Camera::looking_at_head(100, 100, 40, 20, Eigen::Vector3d::Zero());
  RenderOptions opt;
  const RenderOutput out = render_mesh(q.view(), cam, opt);
  const Eigen::Vector2d corner = cam.project(Eigen::Vector3d(1, 1, 0));
  // Inside: drawn and at the right depth. Outside: background.
  EXPECT_GE(out.triangle.at<int>(50, 50), 0);
  EXPECT_NEAR(out.depth.at<float>(50, 50), 20.f, 1e-3);
  EXPECT_EQ(out.triangle.at<int>(2, 2), -1);
  const int inside_px = static_cast<int>(corner.x()) - 1;
  EXPECT_GE(out.triangle.at<int>(50, inside_px), 0);
  EXPECT_EQ(out.triangle.at<int>(50, static_cast<int>(corner.x()) + 2), -1);
  // Facing the front light: brighter than ambient alone.
  EXPECT_GT(out.color.at<cv::Vec3b>(50, 50)[1], 100);
}

TEST(Rasterizer, CullsBackFacesAndKeepsTheNearestSurface) {
  Quad q;
  // Seen from behind, the quad is culled.
  const Camera back = Camera::looking_at_head(64, 64, 40, 20, Eigen::Vector3d::Zero(), {180, 0, 0});
  EXPECT_EQ(cv::countNonZero(render_mesh(q.view(), back, {}).triangle >= 0), 0);
  // Two quads, the nearer one (z = 1) wins the z-test wherever they overlap.
  Quad two;
  two.v.insert(two.v.end(), {-0.5f, -0.5f, 1, 0.5f, -0.5f, 1, 0.5f, 0.5f, 1, -0.5f, 0.5f, 1});
  two.t.insert(two.t.end(), {4, 5, 6, 4, 6, 7});
  const Camera cam = Camera::looking_at_head(64, 64, 40, 20, Eigen::Vector3d::Zero());
  const RenderOutput out = render_mesh({two.v.data(), 8, two.t.data(), 4}, cam, {});
  EXPECT_GE(out.triangle.at<int>(32, 32), 2);
  EXPECT_NEAR(out.depth.at<float>(32, 32), 19.f, 1e-3);
}

TEST(Rasterizer, SamplesTheTextureThroughTheUvs) {
  Quad q;
  cv::Mat tex(64, 64, CV_8UC3, cv::Scalar(0, 0, 0));
  tex(cv::Rect(32, 0, 32, 64)).setTo(cv::Scalar(255, 255, 255));  // right half white (u > 0.5)
  RenderOptions opt;
  opt.texture = &tex;
  opt.lights = {{Eigen::Vector3f(0, 0, -1), 1.f}};
  opt.ambient = 0.f;
  const Camera cam = Camera::looking_at_head(100, 100, 40, 20, Eigen::Vector3d::Zero());
  const RenderOutput out = render_mesh(q.view(), cam, opt);
  // Model +x (u = 1) appears on image right for a frontal camera.
  const Eigen::Vector2d right = cam.project(Eigen::Vector3d(0.5, 0, 0));
  const Eigen::Vector2d left = cam.project(Eigen::Vector3d(-0.5, 0, 0));
  EXPECT_GT(out.color.at<cv::Vec3b>(50, static_cast<int>(right.x()))[0], 200);
  EXPECT_LT(out.color.at<cv::Vec3b>(50, static_cast<int>(left.x()))[0], 50);
}

TEST(Rasterizer, VertexNormalsOfAFlatQuadPointAlongItsNormal) {
  Quad q;
  const auto n = vertex_normals(q.view());
  for (int v = 0; v < 4; ++v) EXPECT_NEAR(n[3 * v + 2], 1.f, 1e-6);
}

}  // namespace
}  // namespace headcast
