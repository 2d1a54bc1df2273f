// Per-view skin masks (core/texture/skin_mask.h) against the renderer's own material IDs:
// a head with a planted dark hairline across the top of its forehead, rendered lit at yaw
// 0 and +-30 degrees over a coloured background; truth per pixel is the triangle the
// z-buffer kept (its sub-geometry: face or head/neck skin, eyeballs, sockets, nothing)
// and, on the face, whether the texel is hair (an unlit render of an ID texture).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/render/head_render.h"  // visible_surface_mask
#include "core/render/rasterizer.h"
#include "core/texture/face_uv.h"
#include "core/texture/skin_mask.h"
#include "core/texture/texture_builder.h"
#include "core/texture/texture_evaluation.h"
#include "synthetic_views.h"

namespace headcast {
namespace {

constexpr int kTex = 512;

int hairline_row(const FaceModel& m, int size) {
  const FaceUvLayout layout = face_uv_layout(m, size);
  float brow_top = 1e9f;
  for (int i = 17; i <= 26; ++i) brow_top = std::min(brow_top, layout.landmarks[i].y);
  return static_cast<int>(brow_top - 0.09f * size);
}

struct View {
  TextureView view;
  cv::Mat depth;       // z-buffer of the visible surface
  cv::Mat truth_skin;  // 255: face or head/neck skin, not hair
  cv::Mat truth_hair;  // 255: the planted hair
};

std::vector<View> scene() {
  const FaceModel& m = test::ict_model();
  const test::SyntheticHead head = test::synthetic_head(kTex);
  // Hair: the forehead above a line 0.09 of the tile over the brows' top, dark brown.
  const int hairline = hairline_row(m, kTex);
  cv::Mat texture = head.texture.clone(), ids(kTex, kTex, CV_8UC3, cv::Scalar(255, 255, 255));
  texture.rowRange(0, hairline).setTo(cv::Scalar(30, 42, 60));
  ids.rowRange(0, hairline).setTo(cv::Scalar(0, 0, 0));

  const std::vector<uint8_t> visible = visible_surface_mask(m);
  std::vector<int32_t> tris;
  std::vector<int> model_triangle;
  for (int t = 0; t < m.num_triangles(); ++t)
    if (visible[t]) {
      tris.insert(tris.end(), &m.triangles()[3 * t], &m.triangles()[3 * t + 3]);
      model_triangle.push_back(t);
    }
  const MeshView mesh{head.truth.data(), m.num_vertices(), tris.data(),
                      static_cast<int>(tris.size() / 3)};
  std::vector<View> out;
  for (double yaw : {0.0, 30.0, -30.0}) {
    const Camera cam =
        Camera::looking_at_head(640, 480, 40, 55, face_centre(m, head.truth), {yaw, 0, 0});
    RenderOptions lit;
    lit.background = cv::Vec3b(60, 120, 150);  // a warm wall: close to skin in hue
    lit.albedo =
        cv::Vec3f(105 / 255.f, 135 / 255.f, 185 / 255.f);  // head and neck in the face's tone
    View v;
    v.view.image = render_textured_head(m, head.truth, texture, cam, lit);
    v.view.landmarks = test::exact_landmarks(m, head.truth, cam);
    v.view.camera = cam;
    const RenderOutput r = render_mesh(mesh, cam, RenderOptions{});
    v.depth = r.depth;
    const cv::Mat id = render_texture_unlit(m, head.truth, ids, cam);
    v.truth_skin = cv::Mat(r.triangle.size(), CV_8U, cv::Scalar(0));
    v.truth_hair = cv::Mat(r.triangle.size(), CV_8U, cv::Scalar(0));
    for (int y = 0; y < r.triangle.rows; ++y)
      for (int x = 0; x < r.triangle.cols; ++x) {
        const int t = r.triangle.at<int32_t>(y, x);
        if (t < 0) continue;
        const int g = m.geometry_of_polygon(m.triangle_polygon()[model_triangle[t]]);
        const bool hair = g == kFace && id.at<cv::Vec3b>(y, x)[1] < 128;
        v.truth_hair.at<uint8_t>(y, x) = hair ? 255 : 0;
        v.truth_skin.at<uint8_t>(y, x) = (g == kFace || g == kHeadNeck) && !hair ? 255 : 0;
      }
    out.push_back(v);
  }
  return out;
}

const std::vector<View>& views() {
  static const std::vector<View> v = scene();
  return v;
}

double precision(const cv::Mat& mask, const cv::Mat& truth) {
  return static_cast<double>(cv::countNonZero(mask & truth)) / std::max(1, cv::countNonZero(mask));
}

TEST(SkinMask, SkinPrecisionAtLeast95PercentAgainstMaterialIds) {
  for (size_t k = 0; k < views().size(); ++k) {
    SCOPED_TRACE("view " + std::to_string(k));
    const View& v = views()[k];
    ASSERT_GT(cv::countNonZero(v.truth_hair), 2000) << "the planted hair must be visible";
    const cv::Mat mask = skin_mask(v.view, v.depth);
    // The mesh's silhouette alone takes the hair in: the test scene needs the colour model.
    const cv::Mat on_mesh = v.depth < std::numeric_limits<float>::infinity();
    EXPECT_LT(precision(on_mesh, v.truth_skin), 0.95);
    EXPECT_GE(precision(mask, v.truth_skin), 0.95);
    // The hair is rejected but for its edge (a row of pixels that mix hair and skin:
    // measured 1-6 %), and most of the skin is kept (brows, lids, lips included).
    EXPECT_LT(cv::countNonZero(mask & v.truth_hair), 0.1 * cv::countNonZero(v.truth_hair));
    EXPECT_GT(cv::countNonZero(mask & v.truth_skin), 0.6 * cv::countNonZero(v.truth_skin));
    std::cout << "[ skin     ] view " << k << ": precision " << precision(mask, v.truth_skin)
              << " (mesh only " << precision(on_mesh, v.truth_skin) << "), skin kept "
              << double(cv::countNonZero(mask & v.truth_skin)) / cv::countNonZero(v.truth_skin)
              << ", hair kept "
              << double(cv::countNonZero(mask & v.truth_hair)) / cv::countNonZero(v.truth_hair)
              << "\n";
  }
}

TEST(SkinMask, TheTextureKeepsTheHairOffTheForehead) {
  const FaceModel& m = test::ict_model();
  const test::SyntheticHead head = test::synthetic_head(kTex);
  std::vector<TextureView> tv;
  for (const View& v : views()) tv.push_back(v.view);
  TextureParams p;
  p.size = kTex;
  // The skin mask's part alone: the hair colour painted back above the hairline (hair.h,
  // tests/core/texture/hair_test.cpp) would put dark texels there on purpose.
  p.hair.enabled = false;
  const TextureBuilder with(m, p);
  p.projective.skin_only = false;
  const TextureBuilder without(m, p);
  // Dark texels (the hair is ~45 in green; the skin over 100) in the chart above the
  // hairline, where the hair was planted.
  const int hairline = hairline_row(m, kTex);
  auto dark = [&](const cv::Mat& tex) {
    int n = 0, chart = 0;
    for (int y = 0; y < hairline; ++y)
      for (int x = 0; x < kTex; ++x) {
        if (!with.layout().chart.at<uint8_t>(y, x) || with.layout().outside.at<uint8_t>(y, x))
          continue;
        ++chart;
        n += tex.at<cv::Vec3b>(y, x)[1] < 80;
      }
    return static_cast<double>(n) / std::max(1, chart);
  };
  const double d_with = dark(with.build(head.truth, tv).face_bgr),
               d_without = dark(without.build(head.truth, tv).face_bgr);
  std::cout << "[ skin     ] dark texels above the hairline: skin-only " << d_with
            << ", every pixel " << d_without << "\n";
  EXPECT_GT(d_without, 0.3);
  EXPECT_LT(d_with, 0.25 * d_without);
}

TEST(SkinMask, WithoutADepthBufferTheBackgroundIsJudgedByColour) {
  const View& v = views()[0];
  const cv::Mat mask = skin_mask(v.view, cv::Mat());
  const cv::Mat background = v.depth == std::numeric_limits<float>::infinity();
  EXPECT_LT(cv::countNonZero(mask & background), 0.01 * cv::countNonZero(background));
}

TEST(SkinMask, BadInputIsAnError) {
  TextureView v = views()[0].view;
  v.image = cv::Mat(480, 640, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(skin_mask(v, cv::Mat()), Error);
  v.image = cv::Mat(480, 640, CV_8UC3,
                    cv::Scalar(255, 255, 255));  // all clipped: no cheeks to learn from
  EXPECT_THROW(skin_mask(v, cv::Mat()), Error);
}

}  // namespace
}  // namespace headcast
