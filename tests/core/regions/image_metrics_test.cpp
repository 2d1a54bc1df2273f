// The similarity measures of paper section 2.3 (core/regions/image_metrics.h), on small
// hand-made cases.
#include <gtest/gtest.h>

#include "core/regions/image_metrics.h"

namespace headcast {
namespace {

// ---- Section 2.3 similarity measures -------------------------------------------------
TEST(Ssim, IdenticalImagesScoreOneAndNoiseLowersIt) {
  cv::Mat a(32, 32, CV_32F);
  cv::randu(a, 0, 255);
  EXPECT_NEAR(ssim(a, a), 1.0, 1e-9);
  cv::Mat b = a.clone(), n(32, 32, CV_32F);
  cv::randn(n, 0, 30);
  b += n;
  const double s = ssim(a, b);
  EXPECT_LT(s, 0.97);
  EXPECT_GT(s, 0.0);
}

TEST(Pca, RecoversTheTrainingScoresAndRanksTheNearestSample) {
  Eigen::MatrixXf samples(5, 4);
  samples << 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 1, 1, 1;
  const PcaModel m = PcaModel::fit(samples, 1.0, 10);
  for (int i = 0; i < 5; ++i) {
    const auto d = m.score_distances(samples.row(i).transpose());
    EXPECT_NEAR(d[i], 0.0, 1e-5);
    for (int j = 0; j < 5; ++j)
      if (j != i) {
        EXPECT_GT(d[j], 0.5);
      }
  }
}

TEST(Lbp, HistogramsAreNormalisedPerCellAndInvariantToBrightness) {
  cv::Mat a(24, 36, CV_32F);
  cv::randu(a, 0, 200);
  const Eigen::VectorXf h = lbp_histograms(a, 3, 2);
  ASSERT_EQ(h.size(), 3 * 2 * 59);
  for (int c = 0; c < 6; ++c) EXPECT_NEAR(h.segment(c * 59, 59).sum(), 1.f, 1e-5);
  cv::Mat brighter = a + 40.f;
  EXPECT_LT((lbp_histograms(brighter, 3, 2) - h).norm(), 1e-6);
}

}  // namespace
}  // namespace headcast
