// Exposure and white-balance compensation between views (core/texture/exposure_compensation.h):
// synthetic renders of one head at yaw 0 and +-30 degrees, with known gains planted on
// the side views' pixels; the solver must find their inverse.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "core/common/error.h"
#include "core/texture/exposure_compensation.h"
#include "core/texture/texture_builder.h"
#include "synthetic_views.h"

namespace headcast {
namespace {

struct Scene {
  test::SyntheticHead head = test::synthetic_head(512);
  std::vector<TextureView> views =
      test::render_views(head, {{0, 0, 0}, {30, 0, 0}, {-30, 0, 0}}, head.truth);
};

const Scene& scene() {
  static const Scene s;
  return s;
}

// The views with view k's pixels multiplied by planted[k] (BGR), saturating, as a camera
// with another exposure and white balance would have taken them.
std::vector<TextureView> planted(const std::vector<TextureView>& views,
                                 const std::vector<cv::Vec3f>& gain) {
  std::vector<TextureView> out = views;
  for (size_t k = 0; k < out.size(); ++k) {
    cv::Mat scaled;
    cv::multiply(views[k].image, cv::Scalar(gain[k][0], gain[k][1], gain[k][2]), scaled, 1.0,
                 CV_8UC3);
    out[k].image = scaled;
  }
  return out;
}

TEST(ExposureCompensation, UnchangedViewsGetNoWhiteBalanceShift) {
  // The renders' white lights are fixed to the camera, as a kiosk's are while the head
  // turns, so the shared points are lit more frontally in the side views (measured: ~7 %
  // brighter): the solved gains are a little below 1, and the same in every channel.
  const ViewGains g = solve_view_gains(test::ict_model(), scene().head.truth, scene().views, 0);
  ASSERT_EQ(g.gain.size(), 3u);
  EXPECT_EQ(g.gain[0], cv::Vec3f(1, 1, 1));  // the reference keeps its exposure
  for (int k = 1; k < 3; ++k) {
    EXPECT_GT(g.shared_points[k], 1000) << "view " << k;
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(g.gain[k][c], 1.0, 0.1) << "view " << k << " channel " << c;
      EXPECT_NEAR(g.gain[k][c], g.gain[k][1], 0.01) << "view " << k << " channel " << c;
    }
  }
}

TEST(ExposureCompensation, RecoversPlantedGainAndWhiteBalanceWithin3Percent) {
  const FaceModel& m = test::ict_model();
  const ViewGains base = solve_view_gains(m, scene().head.truth, scene().views, 0);
  // View 1 darker and warmer (less blue), view 2 brighter and cooler.
  const std::vector<cv::Vec3f> plant = {{1, 1, 1}, {0.70f, 0.80f, 0.90f}, {1.15f, 1.10f, 1.0f}};
  const ViewGains g = solve_view_gains(m, scene().head.truth, planted(scene().views, plant), 0);
  for (int k = 1; k < 3; ++k)
    for (int c = 0; c < 3; ++c) {
      // What the plant adds on top of the views' own (lighting) difference: its inverse.
      const double recovered = g.gain[k][c] / base.gain[k][c];
      EXPECT_NEAR(recovered * plant[k][c], 1.0, 0.03) << "view " << k << " channel " << c;
    }
}

TEST(ExposureCompensation, AnotherReferenceShiftsEveryGainByItsOwn) {
  // With view 1 as the reference, the gains are the same up to one common factor: view
  // 1's gain in the first solution.
  const FaceModel& m = test::ict_model();
  const std::vector<cv::Vec3f> plant = {{1, 1, 1}, {0.70f, 0.80f, 0.90f}, {1.15f, 1.10f, 1.0f}};
  const auto views = planted(scene().views, plant);
  const ViewGains a = solve_view_gains(m, scene().head.truth, views, 0);
  const ViewGains b = solve_view_gains(m, scene().head.truth, views, 1);
  EXPECT_EQ(b.gain[1], cv::Vec3f(1, 1, 1));
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(b.gain[0][c], 1.0 / a.gain[1][c], 0.01);
    EXPECT_NEAR(b.gain[2][c], a.gain[2][c] / a.gain[1][c], 0.01);
  }
}

TEST(ExposureCompensation, TextureBuilderAppliesTheGainsBeforeBlending) {
  TextureParams p;
  p.size = 512;
  const FaceModel& m = test::ict_model();
  const std::vector<cv::Vec3f> plant = {{1, 1, 1}, {0.70f, 0.80f, 0.90f}, {0.70f, 0.80f, 0.90f}};
  const auto views = planted(scene().views, plant);
  const TextureResult clean = TextureBuilder(m, p).build(scene().head.truth, scene().views);
  const TextureResult with = TextureBuilder(m, p).build(scene().head.truth, views);
  p.compensate_exposure = false;
  const TextureResult without = TextureBuilder(m, p).build(scene().head.truth, views);
  ASSERT_EQ(with.view_gains.size(), 3u);
  EXPECT_NEAR(with.view_gains[1][0], 1 / 0.70, 0.1);
  EXPECT_EQ(without.view_gains[1], cv::Vec3f(1, 1, 1));
  // The side cheeks (the tile's left and right thirds at mid height), which the darkened
  // side views dominate: compensated, they are close to the texture from unchanged views.
  double err_with = 0, err_without = 0;
  for (const cv::Rect r : {cv::Rect(90, 230, 60, 60), cv::Rect(362, 230, 60, 60)}) {
    err_with += cv::norm(cv::mean(with.face_bgr(r)) - cv::mean(clean.face_bgr(r)));
    err_without += cv::norm(cv::mean(without.face_bgr(r)) - cv::mean(clean.face_bgr(r)));
  }
  EXPECT_GT(err_without, 10.0);
  EXPECT_LT(err_with, 0.3 * err_without);
}

TEST(ExposureCompensation, BadInputIsAnError) {
  const FaceModel& m = test::ict_model();
  EXPECT_THROW(solve_view_gains(m, scene().head.truth, scene().views, 3), Error);
  EXPECT_THROW(solve_view_gains(m, std::vector<float>(9, 0.f), scene().views, 0), Error);
  auto views = scene().views;
  views[1].image = cv::Mat(480, 640, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(solve_view_gains(m, scene().head.truth, views, 0), Error);
  // One view: nothing to compare, gain 1.
  const ViewGains one = solve_view_gains(m, scene().head.truth, {scene().views[0]}, 0);
  ASSERT_EQ(one.gain.size(), 1u);
  EXPECT_EQ(one.gain[0], cv::Vec3f(1, 1, 1));
}

}  // namespace
}  // namespace headcast
