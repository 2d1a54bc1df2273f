// blend_views' weights on a scene small enough to work out by hand: two flat-coloured
// views of an 8x8 texture that disagree in colour, so every term of the weight (the cosine
// ramp, the sharpening, the per-pixel falloff) shows in the blended texel. The expected
// colours below are computed from the formulas in view_blend.h, not from the code.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "core/texture/view_blend.h"

namespace headcast {
namespace {

constexpr int kSize = 8;
const cv::Vec3b kColourA(200, 40, 0);  // BGR
const cv::Vec3b kColourB(0, 40, 100);

// Two triangles covering the texture; each texel maps to the same point of both views
// (affine identity), and a source's raw weight is the constant `raw_a` / `raw_b`.
BlendInput two_views(float raw_a, float raw_b) {
  BlendInput in;
  in.images.push_back(
      {cv::Mat(kSize, kSize, CV_8UC3, cv::Scalar(kColourA[0], kColourA[1], kColourA[2])), {}, {}});
  in.images.push_back(
      {cv::Mat(kSize, kSize, CV_8UC3, cv::Scalar(kColourB[0], kColourB[1], kColourB[2])), {}, {}});
  const float s = static_cast<float>(kSize);
  in.triangles.push_back({{{0.f, 0.f}, {s, 0.f}, {0.f, s}}, 0, 2});
  in.triangles.push_back({{{s, 0.f}, {s, s}, {0.f, s}}, 0, 2});
  const float raw[2] = {raw_a, raw_b};
  for (int k = 0; k < 2; ++k) {
    TriangleSource t;
    t.source = k;
    const float identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    std::copy(identity, identity + 9, t.m);
    t.weight[0] = 0.f;
    t.weight[1] = 0.f;
    t.weight[2] = raw[k];
    in.sources.push_back(t);
  }
  return in;
}

struct Blended {
  cv::Mat colour, coverage;
};

Blended blend(const BlendInput& in) {
  Blended b{cv::Mat(kSize, kSize, CV_8UC3, cv::Scalar::all(0)),
            cv::Mat(kSize, kSize, CV_8U, cv::Scalar(0))};
  blend_views(in, /*perspective=*/false, b.colour, b.coverage);
  return b;
}

// The texel of (1 - t) * A + t * B, rounded as the blender rounds.
void expect_mix(const cv::Vec3b& got, double t, const char* why) {
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(got[c], (1 - t) * kColourA[c] + t * kColourB[c], 1.0) << why << ", channel " << c;
}

TEST(ViewBlend, TheCosineRampWeighsEachViewAboveTheFloor) {
  BlendInput in = two_views(0.9f, 0.6f);
  in.weight_floor = 0.5f;
  // Shaped weights (r - 0.5) / 0.5: A 0.8, B 0.2; B's share 0.2 / 1.0.
  Blended b = blend(in);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      ASSERT_GT(b.coverage.at<uint8_t>(y, x), 0) << "texel " << x << "," << y << " not written";
      expect_mix(b.colour.at<cv::Vec3b>(y, x), 0.2, "power 1");
    }
  EXPECT_EQ(b.coverage.at<uint8_t>(3, 3), 204);  // round(255 * 0.8)
  // Power 2: 0.64 and 0.04, B's share 0.04 / 0.68.
  in.weight_power = 2;
  b = blend(in);
  expect_mix(b.colour.at<cv::Vec3b>(4, 4), 0.04 / 0.68, "power 2");
  EXPECT_EQ(b.coverage.at<uint8_t>(4, 4), 163);  // round(255 * 0.64)
  // At or below the floor a view gives nothing.
  in = two_views(0.9f, 0.5f);
  in.weight_floor = 0.5f;
  b = blend(in);
  expect_mix(b.colour.at<cv::Vec3b>(2, 5), 0.0, "B at the floor");
}

TEST(ViewBlend, SharpeningLetsTheBetterViewDominate) {
  BlendInput in = two_views(0.8f, 0.4f);
  // Plain weighted mean: B's share 0.4 / 1.2.
  expect_mix(blend(in).colour.at<cv::Vec3b>(1, 1), 0.4 / 1.2, "sharpness 0");
  // Sharpness 2: B's weight 0.4 * (0.4 / 0.8)^2 = 0.1, A's 0.8; B's share 0.1 / 0.9.
  in.sharpness = 2;
  expect_mix(blend(in).colour.at<cv::Vec3b>(1, 1), 0.1 / 0.9, "sharpness 2");
}

TEST(ViewBlend, APixelWeightOfZeroLeavesTheTexelToTheOtherView) {
  BlendInput in = two_views(0.5f, 0.5f);
  // View A's silhouette falloff: 0 on the left half, 1 on the right.
  cv::Mat falloff(kSize, kSize, CV_32F, cv::Scalar(1.f));
  falloff.colRange(0, kSize / 2).setTo(0.f);
  in.images[0].pixel_weight = falloff;
  Blended b = blend(in);
  for (int y = 0; y < kSize; ++y) {
    expect_mix(b.colour.at<cv::Vec3b>(y, 1), 1.0, "left: only B sees it");
    expect_mix(b.colour.at<cv::Vec3b>(y, 6), 0.5, "right: both, equally");
    EXPECT_EQ(b.coverage.at<uint8_t>(y, 1), 128);  // round(255 * 0.5)
  }
}

}  // namespace
}  // namespace headcast
