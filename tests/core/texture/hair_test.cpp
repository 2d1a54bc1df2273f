// core/texture/hair: a head with dark hair above its forehead (planted in the face tile
// above a line over the brows, and over the whole head tile), rendered lit from the front:
// the hair is found with its colour and its hairline's height, and the built texture puts
// it on the scalp; the same head bald is found bald and keeps a plain skin head tile.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/render/head_render.h"
#include "core/render/rasterizer.h"
#include "core/texture/depth_buffer.h"
#include "core/texture/face_uv.h"
#include "core/texture/hair.h"
#include "core/texture/image_band.h"
#include "core/texture/skin_mask.h"
#include "core/texture/texture_builder.h"
#include "core/texture/texture_evaluation.h"
#include "synthetic_views.h"

namespace headcast {
namespace {

constexpr int kTex = 512;
const cv::Vec3b kHair(30, 42, 60), kSkin(105, 135, 185);

struct Scene {
  TextureView view;
  float hairline_y_cm = 0;  // the planted hairline's height on the forehead (model frame)
};

Scene scene(bool hair) {
  const FaceModel& m = test::ict_model();
  const test::SyntheticHead head = test::synthetic_head(kTex);
  const FaceUvLayout layout = face_uv_layout(m, kTex);
  float brow_top = 1e9f;
  for (int i = 17; i <= 26; ++i) brow_top = std::min(brow_top, layout.landmarks[i].y);
  const int hairline = static_cast<int>(brow_top - 0.09f * kTex);
  TextureResult tex;
  tex.face_bgr = head.texture.clone();
  tex.head_bgr = cv::Mat(64, 64, CV_8UC3, cv::Scalar(kSkin[0], kSkin[1], kSkin[2]));
  tex.eyes_bgr = make_eye_texture(m, 64);
  tex.skin = kSkin;
  if (hair) {
    tex.face_bgr.rowRange(0, hairline).setTo(cv::Scalar(kHair[0], kHair[1], kHair[2]));
    tex.head_bgr.setTo(cv::Scalar(kHair[0], kHair[1], kHair[2]));
  }
  Scene s;
  // The planted line's height: the mean y of the face vertices whose texel row is at it.
  double sum = 0;
  int n = 0;
  for (size_t k = 0; k < layout.triangles.size(); ++k)
    for (int c = 0; c < 3; ++c)
      if (std::abs(layout.corners[3 * k + c].y - hairline) < 2.f) {
        const int v = m.triangles()[3 * layout.triangles[k] + c];
        sum += head.truth[3 * v + 1];
        ++n;
      }
  s.hairline_y_cm = static_cast<float>(sum / std::max(1, n));
  const Camera cam =
      Camera::looking_at_head(640, 480, 40, 55, face_centre(m, head.truth), {0, 0, 0});
  RenderOptions lit;
  lit.background = cv::Vec3b(60, 120, 150);
  s.view.image = render_avatar(m, head.truth, texture_atlas(m, tex), cam, lit);
  s.view.landmarks = test::exact_landmarks(m, head.truth, cam);
  s.view.camera = cam;
  return s;
}

TEST(Hair, FoundWithItsColourAndHairlineAndBaldIsBald) {
  const FaceModel& m = test::ict_model();
  const test::SyntheticHead head = test::synthetic_head(kTex);
  const Scene s = scene(true);
  const HairEstimate h = estimate_hair(m, head.truth, s.view, HairParams{});
  ASSERT_TRUE(h.found);
  EXPECT_GT(h.columns, 0.6f);
  // The lit render of the hair albedo: dark and brown (B < G < R), far below the skin.
  EXPECT_LT(h.colour[2], 110);
  EXPECT_LT(h.colour[0], h.colour[1]);
  EXPECT_LT(h.colour[1], h.colour[2]);
  EXPECT_NEAR(h.front_y_cm, s.hairline_y_cm, 0.8);
  // From a z-buffer and skin mask made beforehand (as the texture builder hands them on):
  // the same estimate.
  cv::Mat depth;
  const std::vector<int32_t> tris = visible_triangles(m);
  render_depth(
      MeshView{head.truth.data(), m.num_vertices(), tris.data(), static_cast<int>(tris.size() / 3)},
      s.view.camera, depth);
  const HairEstimate given =
      estimate_hair(s.view, depth, skin_mask(s.view, depth, SkinMaskParams{}), HairParams{});
  ASSERT_TRUE(given.found);
  EXPECT_EQ(given.colour, h.colour);
  EXPECT_EQ(given.front_y_cm, h.front_y_cm);
  EXPECT_FALSE(estimate_hair(s.view, cv::Mat(), cv::Mat(), HairParams{}).found);

  const HairEstimate bald = estimate_hair(m, head.truth, scene(false).view, HairParams{});
  EXPECT_FALSE(bald.found);
  EXPECT_LT(bald.columns, 0.2f);
}

// A fitted head 25 % larger than the bald person's: above the forehead the mesh covers the
// wall behind, a tall non-skin run in every column; it is the wall's colour, so no hair.
TEST(Hair, TheWallAboveATooLargeMeshIsNotHair) {
  const FaceModel& m = test::ict_model();
  const test::SyntheticHead head = test::synthetic_head(kTex);
  std::vector<float> larger = head.truth;
  const Eigen::Vector3d c = face_centre(m, head.truth);
  for (size_t i = 0; i < larger.size(); i += 3)
    for (int k = 0; k < 3; ++k)
      larger[i + k] = static_cast<float>(c[k] + 1.25 * (larger[i + k] - c[k]));
  const Scene s = scene(false);
  const HairEstimate h = estimate_hair(m, larger, s.view, HairParams{});
  EXPECT_FALSE(h.found);
  // Without the wall check the same scene reads as hair: the check is what decides.
  HairParams no_check;
  no_check.min_background_distance = 0;
  EXPECT_TRUE(estimate_hair(m, larger, s.view, no_check).found);
}

TEST(Hair, TheBuiltTexturePutsItOnTheScalpAndNotOnTheNeck) {
  const FaceModel& m = test::ict_model();
  const test::SyntheticHead head = test::synthetic_head(kTex);
  TextureParams p;
  p.size = kTex;
  const TextureBuilder builder(m, p);
  const TextureResult hair = builder.build(head.truth, {scene(true).view});
  ASSERT_TRUE(hair.hair);
  // The scalp's top and the neck's bottom: the head vertices highest and lowest.
  const GeometryRange& g = m.geometries()[kHeadNeck];
  int top = g.v_first, bottom = g.v_first;
  for (int v = g.v_first; v <= g.v_last; ++v) {
    if (head.truth[3 * v + 1] > head.truth[3 * top + 1]) top = v;
    if (head.truth[3 * v + 1] < head.truth[3 * bottom + 1]) bottom = v;
  }
  const auto texel_of = [&](int v) {
    for (int t = 0; t < m.num_triangles(); ++t)
      for (int k = 0; k < 3; ++k)
        if (m.triangles()[3 * t + k] == v) {
          const int i = m.triangle_uv()[3 * t + k];
          if (std::floor(m.uv()[2 * i]) != 1.f) continue;
          const cv::Point2f q =
              uv_to_texel(m.uv()[2 * i] - 1.f, m.uv()[2 * i + 1], hair.head_bgr.cols);
          return cv::Point(std::min(hair.head_bgr.cols - 1, static_cast<int>(q.x)),
                           std::min(hair.head_bgr.rows - 1, static_cast<int>(q.y)));
        }
    return cv::Point(-1, -1);
  };
  const cv::Point at_top = texel_of(top), at_bottom = texel_of(bottom);
  ASSERT_GE(at_top.x, 0);
  ASSERT_GE(at_bottom.x, 0);
  const cv::Vec3b scalp = hair.head_bgr.at<cv::Vec3b>(at_top),
                  neck = hair.head_bgr.at<cv::Vec3b>(at_bottom);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(scalp[c], hair.hair_colour[c], 0.3 * hair.hair_colour[c] + 4) << c;
  EXPECT_EQ(neck, hair.skin);
  // Bald: the head tile is the plain skin tone everywhere.
  const TextureResult bald = builder.build(head.truth, {scene(false).view});
  EXPECT_FALSE(bald.hair);
  const cv::Mat plain(bald.head_bgr.size(), CV_8UC3,
                      cv::Scalar(bald.skin[0], bald.skin[1], bald.skin[2]));
  EXPECT_EQ(cv::norm(bald.head_bgr, plain, cv::NORM_INF), 0);
}

}  // namespace
}  // namespace headcast
