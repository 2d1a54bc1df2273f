// core/texture/texture_compose: the feather ramp around gaps in the photos' coverage is
// wide where a gap reaches the head border (past a side view's silhouette) and narrow
// around a gap the photo part encloses (a fold no view sees into), and zero on the gaps.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/texture/texture_compose.h"

namespace headcast {
namespace {

constexpr int kSide = 512, kDownscale = 8;
constexpr float kFeather = 48, kInner = 16;  // texels

struct Scene {
  cv::Mat coverage, outside;
};
// Covered everywhere but a square gap in the middle and a strip at the left, where the
// area beyond the head border (`outside`) begins.
Scene scene() {
  Scene s{cv::Mat(kSide, kSide, CV_8U, cv::Scalar(255)),
          cv::Mat(kSide, kSide, CV_8U, cv::Scalar(0))};
  s.coverage(cv::Rect(240, 240, 32, 32)).setTo(0);
  s.coverage.colRange(0, 64).setTo(0);
  s.outside.colRange(0, 16).setTo(255);
  return s;
}

// The ramp at a texel (the coarse grid's cell that holds it).
float ramp_at(const cv::Mat& ramp, int x, int y) {
  return ramp.at<float>(y / kDownscale, x / kDownscale);
}

TEST(CoarseFeather, EnclosedGapsTakeTheNarrowBandGapsAtTheBorderTheWideOne) {
  const Scene s = scene();
  cv::Mat scratch;
  const cv::Mat ramp =
      coarse_feather(s.coverage, cv::Mat(), kFeather, kDownscale, scratch, s.outside, kInner);
  ASSERT_EQ(ramp.size(), cv::Size(kSide / kDownscale, kSide / kDownscale));
  EXPECT_EQ(ramp_at(ramp, 256, 256), 0.f);  // on the enclosed gap
  EXPECT_EQ(ramp_at(ramp, 30, 256), 0.f);   // on the border's gap
  // 32 texels beyond the enclosed gap (twice the narrow band): fully photo.
  EXPECT_EQ(ramp_at(ramp, 272 + 36, 256), 1.f);
  // 32 texels beyond the border's gap: still inside its wide band.
  const float wide = ramp_at(ramp, 64 + 36, 256);
  EXPECT_GT(wide, 0.2f);
  EXPECT_LT(wide, 0.9f);
  // Without the head border, both gaps take the wide band.
  const cv::Mat plain = coarse_feather(s.coverage, cv::Mat(), kFeather, kDownscale, scratch);
  EXPECT_NEAR(ramp_at(plain, 272 + 36, 256), wide, 0.05f);
  EXPECT_NEAR(ramp_at(plain, 64 + 36, 256), wide, 0.05f);
}

TEST(CoarseFeather, IgnoredTexelsAreNoGapAndBlendAlphaFollowsTheRamp) {
  Scene s = scene();
  cv::Mat ignore(kSide, kSide, CV_8U, cv::Scalar(0));
  ignore(cv::Rect(240, 240, 32, 32)).setTo(255);  // the chart's own hole (the mouth slit)
  cv::Mat scratch;
  const cv::Mat ramp =
      coarse_feather(s.coverage, ignore, kFeather, kDownscale, scratch, s.outside, kInner);
  EXPECT_EQ(ramp_at(ramp, 256, 256), 1.f);
  cv::Mat alpha;
  blend_alpha(s.coverage, ramp, alpha);
  EXPECT_EQ(alpha.at<uint8_t>(256, 400), 255);
  EXPECT_EQ(alpha.at<uint8_t>(256, 30), 0);
}

}  // namespace
}  // namespace headcast
