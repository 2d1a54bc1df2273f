// The measurement that picks the default texture method (docs/TEXTURE.md): a head that is
// not in the database, with a known texture, seen from the front and at +-30 degrees; its
// shape reconstructed from the frontal view (the shape pipeline with a 60-head database),
// cameras estimated by PnP from the landmarks, both textures built, rendered back into
// each view and compared with it inside the landmark hull.
#include "core/texture/texture_evaluation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/database/head_database.h"
#include "core/model/face_model.h"
#include "core/shape/shape_reconstructor.h"
#include "core/texture/texture_builder.h"
#include "synthetic_views.h"

namespace headcast {
namespace {

TEST(TextureEvaluation, ScoresAPerfectRenderAsPerfectAndNoiseAsWorse) {
  cv::Mat a(100, 100, CV_8UC3);
  cv::randu(a, 0, 255);
  cv::GaussianBlur(a, a, cv::Size(0, 0), 2);
  const cv::Mat mask(100, 100, CV_8U, cv::Scalar(255));
  EXPECT_NEAR(masked_ssim(a, a, mask), 1.0, 1e-6);
  EXPECT_EQ(masked_psnr(a, a, mask), 99.0);
  cv::Mat noise(100, 100, CV_16SC3), b;  // signed: an 8-bit one would clip half of it
  cv::randn(noise, 0, 10);
  cv::add(a, noise, b, cv::noArray(), CV_8UC3);
  EXPECT_LT(masked_ssim(a, b, mask), 0.9);
  EXPECT_NEAR(masked_psnr(a, b, mask), 20 * std::log10(255 / 10.0), 1.5);
}

// The whole avatar's render (texture_atlas) shows the eyes' texture on the eyeballs and the
// head tile's colour off the face; the face tile's render shows neither.
TEST(TextureEvaluation, TheAvatarRenderShowsTheEyesAndTheHeadTile) {
  const FaceModel& m = test::ict_model();
  TextureResult tex;
  tex.face_bgr = cv::Mat(256, 256, CV_8UC3, cv::Scalar(90, 120, 170));
  tex.head_bgr = cv::Mat(64, 64, CV_8UC3, cv::Scalar(40, 200, 40));
  tex.eyes_bgr = cv::Mat(64, 64, CV_8UC3, cv::Scalar(220, 60, 30));
  tex.skin = cv::Vec3b(90, 120, 170);
  const std::vector<float>& x = m.neutral();
  // The front-most vertex of the left eyeball (the cornea's apex) and the face centre.
  const GeometryRange& eye = m.geometries()[kEyeballLeft];
  int front = eye.v_first;
  for (int v = eye.v_first; v <= eye.v_last; ++v)
    if (x[3 * v + 2] > x[3 * front + 2]) front = v;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int v : m.landmark_vertices()) centre += Eigen::Vector3d(x[3 * v], x[3 * v + 1], x[3 * v + 2]) / 68.0;
  const Camera cam = Camera::looking_at_head(640, 480, 40, 60, centre, HeadRotation{});
  const Eigen::Vector2d apex = cam.project(Eigen::Vector3d(x[3 * front], x[3 * front + 1], x[3 * front + 2]));
  const cv::Point at(static_cast<int>(std::lround(apex.x())), static_cast<int>(std::lround(apex.y())));
  const cv::Mat avatar = render_avatar_unlit(m, x, texture_atlas(m, tex), cam);
  const cv::Mat face_only = render_texture_unlit(m, x, tex.face_bgr, cam);
  const cv::Vec3b eye_px = avatar.at<cv::Vec3b>(at), flat_px = face_only.at<cv::Vec3b>(at);
  EXPECT_NEAR(eye_px[0], 220, 3);
  EXPECT_NEAR(eye_px[2], 30, 3);
  EXPECT_LT(std::abs(int(flat_px[0]) - int(flat_px[2])), 10);  // the flat grey, no eye texture
  // Somewhere on the scalp (head tile): its green in the avatar only.
  int green = 0, green_face_only = 0;
  for (int y = 0; y < avatar.rows; ++y)
    for (int xx = 0; xx < avatar.cols; ++xx) {
      green += avatar.at<cv::Vec3b>(y, xx) == cv::Vec3b(40, 200, 40);
      green_face_only += face_only.at<cv::Vec3b>(y, xx) == cv::Vec3b(40, 200, 40);
    }
  EXPECT_GT(green, 1000);
  EXPECT_EQ(green_face_only, 0);
  tex.eyes_bgr.release();
  EXPECT_THROW(texture_atlas(m, tex), Error);
}

TEST(TextureEvaluation, DefaultMethodReproducesTheViewsAndBeatsThePaperMethod) {
  const FaceModel& m = test::ict_model();
  const test::SyntheticHead head = test::synthetic_head(2048);
  // The shape as the product gets it: reconstructed from the frontal view alone.
  const HeadDatabase db = HeadDatabase::build(m, sample_database_heads(m, 60, 20190217));
  const std::vector<TextureView> truth_views = test::render_views(head, {{0, 0, 0}}, head.truth);
  const TextureView& frontal = truth_views[0];
  const PoseIntrinsics k{frontal.camera.fx, frontal.camera.fy, frontal.camera.cx, frontal.camera.cy};
  const std::vector<float> mesh = ShapeReconstructor(m, db).reconstruct(frontal.image, frontal.landmarks, k).vertices;

  const std::vector<TextureView> views = test::render_views(head, {{0, 0, 0}, {30, 0, 0}, {-30, 0, 0}}, mesh);
  // Views the textures were not made from: how the head looks from elsewhere.
  const std::vector<TextureView> held_out = test::render_views(head, {{15, 8, 0}, {-45, 0, 0}, {0, -12, 3}}, mesh);
  EXPECT_NEAR(views[1].yaw_deg, 30, 3);
  EXPECT_NEAR(views[2].yaw_deg, -30, 3);

  TextureScore score[2], unseen[2];
  for (TextureMethod method : {TextureMethod::kPaper, TextureMethod::kProjective}) {
    TextureParams p;
    p.method = method;
    const TextureResult r = TextureBuilder(m, p).build(mesh, views);
    const int i = static_cast<int>(method);
    score[i] = evaluate_texture(m, mesh, r.face_bgr, views);
    unseen[i] = evaluate_texture(m, mesh, r.face_bgr, held_out);
    std::printf("%-10s input views: SSIM %.3f PSNR %.2f dB (", texture_method_name(method), score[i].ssim, score[i].psnr);
    for (const ViewScore& v : score[i].views) std::printf(" %.3f/%.1f", v.ssim, v.psnr);
    std::printf(" )  held-out views: SSIM %.3f PSNR %.2f dB (", unseen[i].ssim, unseen[i].psnr);
    for (const ViewScore& v : unseen[i].views) std::printf(" %.3f/%.1f", v.ssim, v.psnr);
    std::printf(" )\n");
    RecordProperty(std::string(texture_method_name(method)) + "_ssim", std::to_string(score[i].ssim));
    RecordProperty(std::string(texture_method_name(method)) + "_psnr", std::to_string(score[i].psnr));
  }
  const int paper = static_cast<int>(TextureMethod::kPaper), proj = static_cast<int>(TextureMethod::kProjective);
  // The default is the better one, on the input views and on views it never saw.
  EXPECT_EQ(TextureParams{}.method, TextureMethod::kProjective);
  EXPECT_GT(score[proj].ssim, score[paper].ssim + 0.1);
  EXPECT_GT(score[proj].psnr, score[paper].psnr);
  EXPECT_GT(unseen[proj].ssim, unseen[paper].ssim);
  EXPECT_GT(score[proj].ssim, 0.75);
  EXPECT_GT(score[proj].psnr, 21.0);
}

}  // namespace
}  // namespace headcast
