// Both texture modes end to end on synthetic views: a complete face tile, the side
// textures and colours, and the API's errors.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/texture/face_uv.h"
#include "core/texture/skin_texture.h"
#include "core/texture/texture_builder.h"
#include "core/texture/texture_encoding.h"
#include "synthetic_views.h"

namespace headcast {
namespace {

struct Scene {
  test::SyntheticHead head = test::synthetic_head(512);
  std::vector<TextureView> views = test::render_views(head, {{0, 0, 0}, {30, 0, 0}, {-30, 0, 0}}, head.truth);
};

const Scene& scene() {
  static const Scene s;
  return s;
}

TextureParams small_params(TextureMethod method) {
  TextureParams p;
  p.size = 512;
  p.method = method;
  return p;
}

TEST(TextureModes, BothFillTheWholeFaceTileWithoutBlackHoles) {
  const FaceModel& m = test::ict_model();
  for (TextureMethod method : {TextureMethod::kPaper, TextureMethod::kProjective}) {
    SCOPED_TRACE(texture_method_name(method));
    const TextureBuilder builder(m, small_params(method));
    const TextureResult r = builder.build(scene().head.truth, scene().views);
    ASSERT_EQ(r.face_bgr.size(), cv::Size(512, 512));
    ASSERT_EQ(r.face_bgr.type(), CV_8UC3);
    EXPECT_EQ(r.method, method);
    // No texel is left unfilled (black), inside the chart or out.
    int black = 0, dark_in_chart = 0;
    for (int y = 0; y < 512; ++y)
      for (int x = 0; x < 512; ++x) {
        const cv::Vec3b p = r.face_bgr.at<cv::Vec3b>(y, x);
        black += p == cv::Vec3b(0, 0, 0);
        dark_in_chart += builder.layout().chart.at<uint8_t>(y, x) && std::max({p[0], p[1], p[2]}) < 25;
      }
    EXPECT_EQ(black, 0);
    EXPECT_LT(dark_in_chart, 0.001 * cv::countNonZero(builder.layout().chart));
    // The photo content reached the face: the tile's centre (nose, cheeks) is not just
    // the average texture.
    cv::Mat diff;
    cv::absdiff(r.face_bgr, builder.average_texture(), diff);
    EXPECT_GT(cv::mean(diff(cv::Rect(180, 180, 150, 150)))[1], 5.0);
    // The head tile is the skin colour, the eyes have their own texture.
    EXPECT_EQ(r.head_bgr.size(), cv::Size(256, 256));
    EXPECT_EQ(r.head_bgr.at<cv::Vec3b>(10, 10), r.skin);
    EXPECT_EQ(r.eyes_bgr.size(), cv::Size(256, 256));
    EXPECT_GT(r.seconds, 0);
  }
}

TEST(TextureModes, FaceTileFadesToTheHeadTileColourAtTheHeadBorder) {
  const FaceModel& m = test::ict_model();
  const TextureBuilder builder(m, small_params(TextureMethod::kProjective));
  const TextureResult r = builder.build(scene().head.truth, scene().views);
  // The face tile fades to the head tile's colour at the head border (no seam): texels
  // just inside the border of the chart, e.g. at the top of the forehead.
  const cv::Mat& outside = builder.layout().outside;
  int checked = 0;
  for (int x = 150; x < 360; x += 10) {
    int y = 0;
    while (y < 511 && outside.at<uint8_t>(y, x)) ++y;
    const cv::Vec3b p = r.face_bgr.at<cv::Vec3b>(y + 1, x);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], r.skin[c], 6) << "x " << x;
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

TEST(TextureModes, WorkSizeFollowsThePhotosResolution) {
  const FaceModel& m = test::ict_model();
  TextureParams p;  // 2048
  const TextureBuilder adaptive(m, p);
  // 640x480 at 55 cm: ~5 texels per pixel at 2048, so half the size still has two.
  EXPECT_EQ(adaptive.work_size(scene().views), 1024);
  p.min_texels_per_pixel = 0;
  EXPECT_EQ(TextureBuilder(m, p).work_size(scene().views), 2048);
}

TEST(TextureModes, RejectsBadInput) {
  const FaceModel& m = test::ict_model();
  const TextureBuilder builder(m, small_params(TextureMethod::kProjective));
  EXPECT_THROW(builder.build(scene().head.truth, {}), Error);
  EXPECT_THROW(builder.build(std::vector<float>(30, 0.f), scene().views), Error);
  std::vector<TextureView> grey = scene().views;
  cv::cvtColor(grey[1].image, grey[1].image, cv::COLOR_BGR2GRAY);
  EXPECT_THROW(builder.build(scene().head.truth, grey), Error);
  std::vector<TextureView> wrong_camera = scene().views;
  wrong_camera[0].camera.width = 100;
  EXPECT_THROW(builder.build(scene().head.truth, wrong_camera), Error);
  TextureParams bad = small_params(TextureMethod::kPaper);
  bad.size = 8;
  EXPECT_THROW(TextureBuilder(m, bad), Error);
}

TEST(TextureModes, EyeTextureHasAPupilInFrontAndScleraAtTheSides) {
  const FaceModel& m = test::ict_model();
  const cv::Mat eyes = make_eye_texture(m, 256);
  const GeometryRange& eye = m.geometries()[kEyeballLeft];
  // The front-most vertex (the cornea's apex) and the outer vertex furthest to the side.
  int front = eye.v_first, side = eye.v_first;
  for (int v = eye.v_first; v <= eye.v_last; ++v) {
    if (m.neutral()[3 * v + 2] > m.neutral()[3 * front + 2]) front = v;
    if (m.neutral()[3 * v] > m.neutral()[3 * side]) side = v;
  }
  const auto texel_of = [&](int v) {
    for (int i = eye.uv_first; i <= eye.uv_last; ++i)
      if (m.uv_vertex()[i] == v) {
        const cv::Point2f t = uv_to_texel(m.uv()[2 * i], m.uv()[2 * i + 1], 256);
        return eyes.at<cv::Vec3b>(std::min(255, static_cast<int>(t.y)), std::min(255, static_cast<int>(t.x)));
      }
    return cv::Vec3b();
  };
  const EyeColours c;
  EXPECT_LT(cv::norm(cv::Vec3i(texel_of(front)) - cv::Vec3i(c.pupil)), 20);
  EXPECT_LT(cv::norm(cv::Vec3i(texel_of(side)) - cv::Vec3i(c.sclera)), 40);
}

TEST(TextureEncoding, PngIsLosslessJpegDecodesAndBadInputThrows) {
  cv::Mat img(64, 48, CV_8UC3);
  cv::randu(img, 0, 255);
  const std::vector<uint8_t> png = encode_texture(img, true);
  cv::Mat back = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_EQ(back.size(), img.size());
  EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0);
  const std::vector<uint8_t> jpg = encode_texture(img, false, 80);
  ASSERT_GT(jpg.size(), 2u);
  EXPECT_EQ(jpg[0], 0xFF);
  EXPECT_EQ(jpg[1], 0xD8);
  EXPECT_EQ(cv::imdecode(jpg, cv::IMREAD_COLOR).size(), img.size());
  EXPECT_EQ(texture_mime(true), "image/png");
  EXPECT_THROW(encode_texture(cv::Mat(), true), Error);
  EXPECT_THROW(encode_texture(cv::Mat(4, 4, CV_8U), false), Error);
  EXPECT_THROW(encode_texture(img, false, 0), Error);
}

}  // namespace
}  // namespace headcast
