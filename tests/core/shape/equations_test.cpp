// Unit tests of the paper's equations with small hand-computed cases, and their
// properties (METHOD.md, sections 2.4-2.5; the similarity measures of 2.3 are in
// tests/core/regions/image_metrics_test).
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/shape/landmark_morph.h"
#include "core/shape/region_blend.h"
#include "core/shape/region_weights.h"

namespace headcast {
namespace {

// ---- Eq. 1 -----------------------------------------------------------------------
TEST(Eq1Weights, InverseErrorsOfTheThreeBestNormalised) {
  // Errors 2, 1, 4, 9 -> I = {1, 0, 2}; 1/E = 1, 0.5, 0.25 -> W = 4/7, 2/7, 1/7.
  const RegionWeights w = region_weights({2.0, 1.0, 4.0, 9.0}, {3, 10.0});
  ASSERT_EQ(w.heads, (std::vector<int>{1, 0, 2}));
  EXPECT_NEAR(w.weights[0], 4.0 / 7, 1e-12);
  EXPECT_NEAR(w.weights[1], 2.0 / 7, 1e-12);
  EXPECT_NEAR(w.weights[2], 1.0 / 7, 1e-12);
}

TEST(Eq1Weights, SumToOneForAnyErrors) {
  uint32_t s = 12345;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> e(20);
    for (double& v : e) v = 0.01 + ((s = s * 1664525u + 1013904223u) >> 8) / double(1 << 24);
    const RegionWeights w = region_weights(e);
    EXPECT_NEAR(std::accumulate(w.weights.begin(), w.weights.end(), 0.0), 1.0, 1e-12);
    for (double x : w.weights) EXPECT_GT(x, 0.0);
    EXPECT_TRUE(w.heads.size() == 1 || w.heads.size() == 3);
  }
}

TEST(Eq1Weights, KeepsOneMatchWhenTheSecondIsMuchWorse) {
  // E_2 / E_1 = 2 > 1.5: a single match with weight 1.
  const RegionWeights w = region_weights({1.0, 2.0, 2.1, 5.0});
  ASSERT_EQ(w.heads.size(), 1u);
  EXPECT_EQ(w.heads[0], 0);
  EXPECT_DOUBLE_EQ(w.weights[0], 1.0);
  // E_2 / E_1 = 1.4: three matches.
  EXPECT_EQ(region_weights({1.0, 1.4, 2.1, 5.0}).heads.size(), 3u);
  // An exact match takes everything.
  const RegionWeights exact = region_weights({0.5, 0.0, 0.5});
  ASSERT_EQ(exact.heads.size(), 1u);
  EXPECT_EQ(exact.heads[0], 1);
}

// ---- Eq. 2 -----------------------------------------------------------------------
TEST(Eq2Blend, WeightedSumOfTheSelectedHeads) {
  const std::vector<float> heads = {0, 0, 0, /**/ 1, 2, 3, /**/ 10, 20, 30};  // 3 heads, 1 vertex
  RegionWeights w;
  w.heads = {1, 2};
  w.weights = {0.75, 0.25};
  const auto out = blend_heads(heads.data(), 1, w);
  EXPECT_FLOAT_EQ(out[0], 0.75f * 1 + 0.25f * 10);
  EXPECT_FLOAT_EQ(out[1], 0.75f * 2 + 0.25f * 20);
  EXPECT_FLOAT_EQ(out[2], 0.75f * 3 + 0.25f * 30);
}

// ---- Eq. 7 -----------------------------------------------------------------------
TEST(Eq7TransitionWeight, ValuesAtTheDocumentedPoints) {
  EXPECT_NEAR(transition_weight(0.0), 1.013 - 1.019, 1e-12);  // about 0
  EXPECT_NEAR(transition_weight(0.264), 1.013 - 1.019 / 2, 1e-12);  // 0.5035
  EXPECT_NEAR(transition_weight(2.0), 1.013 - 1.019 / (1 + std::pow(2.0 / 0.264, 3.244)), 1e-12);
  EXPECT_GT(transition_weight(2.0), 0.99);
  for (double d = 0; d < 3; d += 0.01) EXPECT_LE(transition_weight(d), transition_weight(d + 0.01));
}

// ---- Eq. 3-8 ---------------------------------------------------------------------
// A row of 21 vertices along x in [-1, 1]; the added region is all of them, the base
// overlaps it on every vertex. Base at z = 0, added model at z = 1.
struct Strip {
  std::vector<float> base, added;
  std::vector<int> all;
  Strip() {
    for (int i = 0; i <= 20; ++i) {
      const float x = -1.f + i * 0.1f;
      base.insert(base.end(), {x, 0.f, 0.f});
      added.insert(added.end(), {x, 0.f, 1.f});
      all.push_back(i);
    }
  }
};

TEST(Eq3to8Stitch, MovesTheAddedRegionHalfWayThenBlends) {
  Strip s;
  const StitchReport rep = stitch_region(s.base, s.all, s.added, s.all);
  // Eq. 3: s_BA = mean(v^B - v^A) = (0, 0, -1); Eq. 4 moves the added region to z = 0.5.
  EXPECT_FLOAT_EQ(rep.offset[2], -1.f);
  for (int i = 0; i <= 20; ++i) EXPECT_FLOAT_EQ(s.added[3 * i + 2], 0.5f);
  // Eq. 5: extent 2 in x (and the minimum, 1e-6, in y where the strip is flat).
  EXPECT_NEAR(rep.extent[0], 2.f, 1e-5);
}

TEST(Eq3to8Stitch, AddedRegionDominatesAtItsCentreAndFadesAtItsBorder) {
  Strip s;
  // No offset between the overlapping parts, so the blend shows the weights directly:
  // base z = 0, added z = 1 only at vertices outside the overlap set.
  std::vector<int> overlap = {};  // empty overlap -> s_BA = 0
  std::vector<float> base(s.base), added(s.added);
  // y extent must be non-degenerate for Eq. 6; give the strip a second row.
  stitch_region(base, overlap, added, s.all);
  const float centre = base[3 * 10 + 2];           // delta = 0 -> weight 1 - twf(0) ~ 1
  const float border = base[3 * 0 + 2];           // |x| = 1 -> delta = 0.5 -> ~0.1
  EXPECT_NEAR(centre, std::clamp(1.0 - transition_weight(0.0), 0.0, 1.0), 1e-6);
  EXPECT_GT(centre, 0.99f);
  EXPECT_NEAR(border, 1.0 - transition_weight(0.5), 1e-5);
  EXPECT_LT(border, 0.15f);
  // Monotone fade from the centre outwards.
  for (int i = 10; i < 20; ++i) EXPECT_GE(base[3 * i + 2], base[3 * (i + 1) + 2]);
}

TEST(Eq3to8Stitch, VerticesOutsideTheRegionAreUntouched) {
  Strip s;
  std::vector<int> half(s.all.begin(), s.all.begin() + 10);
  const std::vector<float> before = s.base;
  stitch_region(s.base, s.all, s.added, half);
  for (int i = 10; i <= 20; ++i)
    for (int d = 0; d < 3; ++d) EXPECT_EQ(s.base[3 * i + d], before[3 * i + d]);
}

// ---- Eq. 11 ----------------------------------------------------------------------
TEST(Eq11AdjustmentWeight, LogisticFallOff) {
  EXPECT_NEAR(adjustment_weight(0, 1, 1), 1 - 1 / (1 + std::exp(3.5)), 1e-12);  // 0.97
  EXPECT_NEAR(adjustment_weight(0.5 * 4 * 2, 2, 2), 0.5, 1e-12);  // d = 0.5 sigma^2 k
  EXPECT_LT(adjustment_weight(10, 1, 1), 1e-20);
}

// ---- Eq. 9-14 --------------------------------------------------------------------
TEST(Eq9to14Morph, OneIsolatedFeatureMovesItsVertexAndFadesAway) {
  // Vertices on a line; landmark 0 at vertex 0 (x = 0), all other landmarks far away
  // with zero displacement.
  std::vector<float> x;
  for (int i = 0; i < 50; ++i) x.insert(x.end(), {i * 0.2f, 0.f, 0.f});
  std::array<int, 68> lm;
  std::array<Eigen::Vector3f, 68> F;
  for (int i = 0; i < 68; ++i) {
    lm[i] = 49;
    F[i] = Eigen::Vector3f(x[3 * 49], 0, 0);  // f_i = 0
  }
  lm[0] = 0;
  F[0] = Eigen::Vector3f(0, 0.5f, 0);  // f_0 = (0, 0.5, 0)
  MorphParams p;
  p.sigma.fill(1.f);
  p.k = {1.f, 1.f, 1.f};
  p.max_sigma = {10.f, 0.f, 0.f};  // only the first pass runs any feature
  morph_pass(x, lm, F, p, 0);
  // Vertex 0 is at distance 0.5 from F_0 -> awf(0.5) = 0.5 with sigma^2 k = 1:
  // r_0 = 0.5 + 67 * awf(9.8 ~ far) -> s = 0.5 * f_0.
  EXPECT_NEAR(x[1], 0.5 * adjustment_weight(0.5, 1, 1), 1e-4);
  // Far vertices barely move.
  EXPECT_NEAR(x[3 * 30 + 1], 0.f, 1e-4);
}

TEST(Eq9to14Morph, ThreePassesPutTheLandmarkVerticesOnTheirTargets) {
  // A 40 x 40 grid (cm), 68 landmark vertices spread over it 2-2.5 cm apart, targets
  // moved by up to 3 mm. The fine features (sigma <= 0.9, which take part in all three
  // passes) end within 0.5 mm of their targets; the large ones (jaw, brows: only the
  // first, general pass) are averaged with their neighbours by Eq. 14's r_j > 1 rule,
  // so for them we require only that the morph removes most of the displacement.
  std::vector<float> x;
  for (int j = 0; j < 40; ++j)
    for (int i = 0; i < 40; ++i) x.insert(x.end(), {i * 0.5f - 10.f, j * 0.5f - 10.f, 0.f});
  std::array<int, 68> lm;
  std::array<Eigen::Vector3f, 68> F;
  uint32_t s = 7;
  auto rnd = [&] { return float(((s = s * 1664525u + 1013904223u) >> 8) / double(1 << 24) - 0.5); };
  double before = 0;
  for (int i = 0; i < 68; ++i) {
    lm[i] = (i % 8) * 5 + 2 + ((i / 8) * 4 + 2) * 40;  // a 8 x 9 lattice of vertices
    F[i] = Eigen::Vector3f(&x[3 * lm[i]]) + Eigen::Vector3f(0.6f * rnd(), 0.6f * rnd(), 0.f);
    before += (Eigen::Vector3f(&x[3 * lm[i]]) - F[i]).norm();
  }
  const MorphParams p;
  morph_to_landmarks(x, lm, F, p);
  double worst_fine = 0, after = 0;
  for (int i = 0; i < 68; ++i) {
    const double r = (Eigen::Vector3f(&x[3 * lm[i]]) - F[i]).norm();
    after += r;
    if (p.sigma[i] <= p.max_sigma[2]) worst_fine = std::max(worst_fine, r);
  }
  std::printf("landmark residual: fine features at most %.3f mm; mean over all %.3f mm (before %.3f mm)\n",
              worst_fine * 10, after / 68 * 10, before / 68 * 10);
  EXPECT_LT(worst_fine, 0.05);
  EXPECT_LT(after, 0.5 * before);
}

}  // namespace
}  // namespace headcast
