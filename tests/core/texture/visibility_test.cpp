// Visibility in the projective mode: a texel takes colour only from views that see it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/database/head_database.h"
#include "core/texture/depth_buffer.h"
#include "core/texture/image_band.h"  // visible_triangles
#include "core/texture/projective_texture.h"
#include "synthetic_views.h"

namespace headcast {
namespace {

// Two quads facing +z: a 10 x 10 cm one at z = 0 (the one we texture) and a 4 x 4 cm one
// at z = 3 in front of its centre. Triangles are counter-clockwise seen from +z.
struct TwoQuads {
  std::vector<float> v{-5, -5, 0, 5, -5, 0, 5, 5, 0, -5, 5, 0,   // back
                       -2, -2, 3, 2, -2, 3, 2, 2, 3, -2, 2, 3};  // front
  std::vector<int32_t> back{0, 1, 2, 0, 2, 3};
  std::vector<int32_t> both{0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7};
  std::vector<float> normals =
      std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  static constexpr int kTexels = 64;
  // The back quad's texel layout: x, y in [-5, 5] cm over the 64 x 64 texels, y up.
  static cv::Point2f texel(float x, float y) {
    return {(x + 5) / 10 * kTexels, (5 - y) / 10 * kTexels};
  }
  std::vector<cv::Point2f> corners() const {
    std::vector<cv::Point2f> out;
    for (int i : back) out.push_back(texel(v[3 * i], v[3 * i + 1]));
    return out;
  }
  MeshView surface() const { return {v.data(), 8, back.data(), 2, nullptr, nullptr}; }
  MeshView occluders(bool with_front) const {
    return {v.data(),           8,       with_front ? both.data() : back.data(),
            with_front ? 4 : 2, nullptr, nullptr};
  }
};

cv::Mat coverage_of(const TwoQuads& q, bool front_occludes) {
  TextureView view;
  view.camera = Camera::looking_at_head(200, 200, 40, 40, Eigen::Vector3d::Zero());
  view.image = cv::Mat(200, 200, CV_8UC3, cv::Scalar(0, 0, 255));
  std::vector<ViewVisibility> scratch;
  cv::Mat colour, coverage;
  project_views(q.surface(), q.corners(), 1.f, q.normals, q.occluders(front_occludes), {view},
                ProjectiveParams{}, TwoQuads::kTexels, scratch, colour, coverage);
  return coverage;
}

TEST(Visibility, TexelsHiddenBehindANearerSurfaceAreNotSeen) {
  const TwoQuads q;
  const cv::Mat covered = coverage_of(q, true);
  const cv::Mat open = coverage_of(q, false);
  // From 40 cm the front quad hides the back quad where |x|, |y| < 2 * 40 / 37 = 2.16 cm.
  int hidden = 0, seen = 0;
  for (int y = 0; y < TwoQuads::kTexels; ++y)
    for (int x = 0; x < TwoQuads::kTexels; ++x) {
      const float cx = (x + 0.5f) / TwoQuads::kTexels * 10 - 5,
                  cy = 5 - (y + 0.5f) / TwoQuads::kTexels * 10;
      const float r = std::max(std::abs(cx), std::abs(cy));
      if (r < 1.9f) {
        EXPECT_EQ(covered.at<uint8_t>(y, x), 0) << "hidden texel " << x << "," << y << " was seen";
        EXPECT_GT(open.at<uint8_t>(y, x), 0)
            << "without the occluder texel " << x << "," << y << " is not seen";
        ++hidden;
      } else if (r > 3.f &&
                 r < 4.f) {  // clear of the occluder's edge and the quad's own silhouette
        EXPECT_GT(covered.at<uint8_t>(y, x), 0)
            << "visible texel " << x << "," << y << " was not seen";
        ++seen;
      }
    }
  EXPECT_GT(hidden, 100);
  EXPECT_GT(seen, 100);
}

TEST(Visibility, DepthBufferAgreesWithTheRenderer) {
  const FaceModel& m = test::ict_model();
  const std::vector<float> x = sample_database_heads(m, 1, 4242)[0].vertices;
  // The surface the texturer's z-buffers hold (skin, sockets, eyeballs): the thin eye
  // layers left out there would only z-fight.
  const std::vector<uint8_t> visible = visible_surface_mask(m);
  std::vector<int32_t> tris;
  for (int t = 0; t < m.num_triangles(); ++t)
    if (visible[t]) tris.insert(tris.end(), &m.triangles()[3 * t], &m.triangles()[3 * t] + 3);
  const MeshView mesh{x.data(), m.num_vertices(), tris.data(), static_cast<int>(tris.size() / 3),
                      nullptr,  nullptr};
  const Camera cam = Camera::looking_at_head(320, 240, 40, 55, face_centre(m, x), {25, 5, 0});
  RenderOptions opt;
  opt.lights.clear();
  const cv::Mat reference = render_mesh(mesh, cam, opt).depth;
  cv::Mat depth;
  render_depth(mesh, cam, depth);
  int both = 0, agree = 0, only_one = 0;
  for (int y = 0; y < depth.rows; ++y)
    for (int xx = 0; xx < depth.cols; ++xx) {
      const float a = depth.at<float>(y, xx), b = reference.at<float>(y, xx);
      if (std::isfinite(a) != std::isfinite(b)) ++only_one;
      if (!std::isfinite(a) || !std::isfinite(b)) continue;
      ++both;
      agree += std::abs(a - b) < 1e-3f;
    }
  std::printf("depth: %d pixels drawn by both, %d agree within 10 um, %d drawn by one only\n", both,
              agree, only_one);
  ASSERT_GT(both, 10000);
  // Exactly-on-an-edge pixel centres may fall to the other triangle: a handful.
  EXPECT_GT(agree, 0.995 * both);
  EXPECT_LT(only_one, 0.002 * both);
}

TEST(Visibility, AWindowedDepthBufferIsTheWholeOneInsideItsWindowAndEmptyOutside) {
  const FaceModel& m = test::ict_model();
  const std::vector<float> x = sample_database_heads(m, 1, 4242)[0].vertices;
  const std::vector<int32_t> tris = visible_triangles(m);
  const MeshView mesh{x.data(), m.num_vertices(), tris.data(), static_cast<int>(tris.size() / 3),
                      nullptr,  nullptr};
  const Camera cam = Camera::looking_at_head(320, 240, 40, 55, face_centre(m, x), {25, 5, 0});
  cv::Mat whole;
  render_depth(mesh, cam, whole);
  // A window inside the image across the face, and one off the image's right edge (the clip
  // is then the two's overlap).
  for (const cv::Rect window : {cv::Rect(130, 70, 60, 80), cv::Rect(150, 60, 200, 120)}) {
    cv::Mat windowed;
    render_depth(mesh, cam, window, windowed);
    const cv::Rect inside = window & cv::Rect(0, 0, cam.width, cam.height);
    int drawn = 0, differ = 0, outside_drawn = 0, head_outside = 0;
    for (int y = 0; y < whole.rows; ++y)
      for (int xx = 0; xx < whole.cols; ++xx) {
        const float a = whole.at<float>(y, xx), b = windowed.at<float>(y, xx);
        if (!inside.contains({xx, y})) {
          outside_drawn += std::isfinite(b);
          head_outside += std::isfinite(a);
          continue;
        }
        drawn += std::isfinite(a);
        // The same planes, stepped from a span's clipped start: float rounding only.
        differ +=
            std::isfinite(a) != std::isfinite(b) || (std::isfinite(a) && std::abs(a - b) > 1e-4f);
      }
    ASSERT_GT(drawn, 3000) << window;
    ASSERT_GT(head_outside, 1000) << window;  // the window cuts the head
    EXPECT_EQ(differ, 0) << window;
    EXPECT_EQ(outside_drawn, 0) << window;
  }
}

// A 20 x 20 square of head on a 60 x 50 z-buffer, eroded by a 3 x 3 square twice: the
// 16 x 16 square inside it, and nothing outside the window.
TEST(Visibility, InsideTheSilhouetteIsTheHeadShrunkByTheErosionAndOnlyInTheWindow) {
  cv::Mat depth(50, 60, CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  depth(cv::Rect(10, 15, 20, 20)).setTo(40.f);
  const cv::Mat inside = inside_silhouette(depth, cv::Rect(0, 0, 60, 50), cv::Mat(), 2);
  ASSERT_EQ(inside.size(), depth.size());
  ASSERT_EQ(inside.type(), CV_8U);
  EXPECT_EQ(cv::countNonZero(inside), 16 * 16);
  EXPECT_EQ(cv::countNonZero(inside(cv::Rect(12, 17, 16, 16))), 16 * 16);
  // A window over the square's left half: its part of the shrunk square, the erosion reading
  // the head beyond the window's edge as OpenCV's erode reads a border (as head).
  const cv::Mat left = inside_silhouette(depth, cv::Rect(0, 0, 20, 50), cv::Mat(), 2);
  EXPECT_EQ(cv::countNonZero(left(cv::Rect(20, 0, 40, 50))), 0);
  EXPECT_EQ(cv::countNonZero(left), 8 * 16);
  const cv::Mat none = inside_silhouette(depth, cv::Rect(70, 0, 10, 10), cv::Mat(), 2);
  EXPECT_EQ(cv::countNonZero(none), 0);
  // A window partly outside the image is clipped to it.
  EXPECT_EQ(cv::countNonZero(inside_silhouette(depth, cv::Rect(-10, -10, 90, 90), cv::Mat(), 2)),
            16 * 16);
  // One pass of an elliptic kernel (the view consistency's): a 5 x 5 ellipse reaches 2 px.
  const cv::Mat ellipse = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5));
  const cv::Mat once = inside_silhouette(depth, cv::Rect(0, 0, 60, 50), ellipse);
  EXPECT_EQ(cv::countNonZero(once), 16 * 16);
  EXPECT_EQ(cv::countNonZero(once(cv::Rect(12, 17, 16, 16))), 16 * 16);
}

}  // namespace
}  // namespace headcast
