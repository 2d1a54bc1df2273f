// core/texture/seam_score: CIEDE2000 against Sharma, Wu and Dalal's published test pairs,
// and the seam score on textures whose two sides are known.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/texture/seam_score.h"

namespace headcast {
namespace {

TEST(Ciede2000, MatchesThePublishedTestPairs) {
  // Sharma, Wu, Dalal (2005), "The CIEDE2000 color-difference formula", Table 1: pairs 1,
  // 2, 7, 17 and 25 (L*, a*, b* of both colours, then the difference).
  struct Pair {
    cv::Vec3d a, b;
    double de;
  };
  const Pair pairs[] = {
      {{50.0000, 2.6772, -79.7751}, {50.0000, 0.0000, -82.7485}, 2.0425},
      {{50.0000, 3.1571, -77.2803}, {50.0000, 0.0000, -82.7485}, 2.8615},
      {{50.0000, 0.0000, 0.0000}, {50.0000, -1.0000, 2.0000}, 2.3669},
      {{50.0000, 2.5000, 0.0000}, {73.0000, 25.0000, -18.0000}, 27.1492},
      {{60.2574, -34.0099, 36.2677}, {60.4626, -34.1751, 39.4387}, 1.2644},
  };
  for (const Pair& p : pairs) {
    EXPECT_NEAR(ciede2000_lab(p.a, p.b), p.de, 1e-4) << p.a << " vs " << p.b;
    EXPECT_NEAR(ciede2000_lab(p.b, p.a), p.de, 1e-4);  // symmetric
  }
  EXPECT_DOUBLE_EQ(ciede2000(cv::Vec3b(90, 120, 200), cv::Vec3b(90, 120, 200)), 0.0);
  // sRGB white against black: L* 100 against 0.
  EXPECT_NEAR(ciede2000(cv::Vec3b(255, 255, 255), cv::Vec3b(0, 0, 0)), 100.0, 0.01);
}

// A 512-texel tile: photo colour on the left, fill on the right, a feathered band of
// `feather` texels between them (as TextureBuilder blends), the chart everywhere.
struct Tile {
  cv::Mat texture, alpha, chart;
};
Tile two_sided(const cv::Vec3b& photo, const cv::Vec3b& fill, int feather = 8) {
  const int n = 512;
  Tile t{cv::Mat(n, n, CV_8UC3), cv::Mat(n, n, CV_8U), cv::Mat(n, n, CV_8U, cv::Scalar(255))};
  for (int x = 0; x < n; ++x) {
    const double w = std::clamp((n / 2 + feather / 2.0 - x) / feather, 0.0, 1.0);  // 1: photo
    const cv::Vec3b c(static_cast<uint8_t>(std::lround(w * photo[0] + (1 - w) * fill[0])),
                      static_cast<uint8_t>(std::lround(w * photo[1] + (1 - w) * fill[1])),
                      static_cast<uint8_t>(std::lround(w * photo[2] + (1 - w) * fill[2])));
    t.texture.col(x).setTo(cv::Scalar(c[0], c[1], c[2]));
    t.alpha.col(x).setTo(cv::Scalar(std::lround(255 * w)));
  }
  return t;
}

TEST(SeamScore, IsTheColourDifferenceBetweenTheTwoSides) {
  const cv::Vec3b skin(120, 150, 200), greyer(130, 145, 175);
  const Tile t = two_sided(skin, greyer);
  const SeamScore s = seam_score(t.texture, t.alpha, t.chart);
  ASSERT_GT(s.pairs, 1000);
  EXPECT_NEAR(s.mean_de, ciede2000(skin, greyer), 0.05);
  EXPECT_NEAR(s.p95_de, ciede2000(skin, greyer), 0.05);
  EXPECT_GT(ciede2000(skin, greyer), 3);  // the scene is a visible seam

  const Tile same = two_sided(skin, skin);
  EXPECT_LT(seam_score(same.texture, same.alpha, same.chart).mean_de, 0.01);
}

TEST(SeamScore, CountsOnlyTheChartAndNeedsABoundary) {
  const cv::Vec3b skin(120, 150, 200);
  Tile t = two_sided(skin, skin);
  // A hole in the chart (the mouth, say) next to the photo part, in another colour and
  // with no photo: it is not fill, so it is no seam.
  const cv::Rect hole(100, 200, 40, 40);
  t.texture(hole).setTo(cv::Scalar(0, 0, 255));
  t.alpha(hole).setTo(0);
  t.chart(hole).setTo(0);
  EXPECT_LT(seam_score(t.texture, t.alpha, t.chart).mean_de, 0.01);

  const cv::Mat all_photo(512, 512, CV_8U, cv::Scalar(255));
  EXPECT_EQ(seam_score(t.texture, all_photo, t.chart).pairs, 0);
  EXPECT_THROW(seam_score(t.texture, t.alpha, cv::Mat(256, 256, CV_8U)), Error);
}

}  // namespace
}  // namespace headcast
