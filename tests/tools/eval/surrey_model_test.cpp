// The Surrey Face Model fixture (tests/data/sfm) and its deterministic sampler.
#include "tools/eval/surrey_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "core/common/error.h"

namespace headcast::eval {
namespace {

const SurreyModel& sfm() {
  static const SurreyModel m = SurreyModel::load_fixture();
  return m;
}

TEST(SurreyModel, LoadsTheFixtureWithTheReadmesMeanBoundingBox) {
  const std::vector<float>& x = sfm().mean_mm();
  ASSERT_EQ(x.size(), 3448u * 3);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (size_t i = 0; i < x.size(); i += 3)
    for (int c = 0; c < 3; ++c)
      lo[c] = std::min(lo[c], double(x[i + c])), hi[c] = std::max(hi[c], double(x[i + c]));
  // README: from (-74.5, -82.6, -103.6) to (74.1, 105.3, 3.4) mm, rounded to 0.1 mm.
  const Eigen::Vector3d want_lo(-74.5, -82.6, -103.6), want_hi(74.1, 105.3, 3.4);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(lo[c], want_lo[c], 0.051) << "axis " << c;
    EXPECT_NEAR(hi[c], want_hi[c], 0.051) << "axis " << c;
  }
  EXPECT_EQ(sfm().triangles().size(), 6736u * 3);
  EXPECT_EQ(sfm().uv_eos().size(), 3448u * 2);
  EXPECT_NEAR(sfm().eigenvalues().front(), 56502.4, 0.1);
  EXPECT_NEAR(sfm().eigenvalues().back(), 45.58, 0.01);
}

TEST(SurreyModel, LandmarkMapHasFiftyFixedPointsAndTheReadmesUndefinedOnes) {
  int fixed = 0;
  for (int i = 0; i < 68; ++i) {
    const int id = i + 1;
    const SurreyLandmark k = sfm().landmark_kinds()[i];
    if (id <= 8)
      EXPECT_EQ(k, SurreyLandmark::kContourRight) << id;
    else if (id >= 10 && id <= 17)
      EXPECT_EQ(k, SurreyLandmark::kContourLeft) << id;
    else if (id == 61 || id == 65)
      EXPECT_EQ(k, SurreyLandmark::kUndefined) << id;
    else
      EXPECT_EQ(k, SurreyLandmark::kFixed) << id;
    EXPECT_EQ(sfm().landmark_defined(i), k == SurreyLandmark::kFixed) << id;
    fixed += k == SurreyLandmark::kFixed;
  }
  EXPECT_EQ(fixed, 50);
  // README: nose tip 31 -> v114, outer eye corners 37 / 46 -> v177 / v610, chin 9 -> v33.
  EXPECT_EQ(sfm().landmark_vertices()[30], 114);
  EXPECT_EQ(sfm().landmark_vertices()[36], 177);
  EXPECT_EQ(sfm().landmark_vertices()[45], 610);
  EXPECT_EQ(sfm().landmark_vertices()[8], 33);
  // The subject's right eye is at x < 0, the left at x > 0; the chin below the eyes (+y up).
  const auto& x = sfm().mean_mm();
  EXPECT_LT(x[3 * 177], -30);
  EXPECT_GT(x[3 * 610], 30);
  EXPECT_LT(x[3 * 33 + 1], x[3 * 177 + 1] - 80);
}

TEST(SurreyModel, FrontTrianglesAreCounterClockwiseWithOutwardNormals) {
  // README: all front-of-face triangles have +z normals with cross(v1-v0, v2-v0).
  const auto& x = sfm().mean_mm();
  const auto& t = sfm().triangles();
  int front = 0, plus_z = 0;
  for (size_t f = 0; f < t.size(); f += 3) {
    const Eigen::Vector3f a(&x[3 * t[f]]), b(&x[3 * t[f + 1]]), c(&x[3 * t[f + 2]]);
    const Eigen::Vector3f n = (b - a).cross(c - a);
    if (std::abs(a.x()) > 40 || a.z() < -25) continue;  // the front of the face
    ++front;
    plus_z += n.z() > 0;
  }
  EXPECT_GT(front, 1500);
  EXPECT_GT(plus_z, 0.97 * front);
}

TEST(SurreyModel, SamplingIsDeterministicTruncatedAndSeedsDiffer) {
  const std::vector<float> a = sample_surrey_coefficients(11), b = sample_surrey_coefficients(11),
                           c = sample_surrey_coefficients(12);
  ASSERT_EQ(a.size(), 63u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(sfm().sample_mm(a), sfm().sample_mm(b));
  // N(0, 1) truncated at 3: mean 0, variance 0.973.
  double sum = 0, sq = 0, n = 0, largest = 0;
  for (uint64_t seed = 0; seed < 200; ++seed)
    for (float v : sample_surrey_coefficients(seed))
      sum += v, sq += v * v, ++n, largest = std::max(largest, double(std::abs(v)));
  EXPECT_NEAR(sum / n, 0, 0.03);
  EXPECT_NEAR(sq / n, 0.973, 0.04);
  EXPECT_LE(largest, 3.0);
  EXPECT_GT(largest, 2.5);
}

TEST(SurreyModel, SampleIsMeanPlusScaledBasis) {
  EXPECT_EQ(sfm().sample_mm({}), sfm().mean_mm());
  // One sd of component 0 moves each vertex by sqrt(56502 / 3448) = 4.05 mm RMS (README).
  const std::vector<float> s = sfm().sample_mm({1.f});
  double sq = 0;
  for (size_t i = 0; i < s.size(); ++i) sq += std::pow(s[i] - sfm().mean_mm()[i], 2);
  EXPECT_NEAR(std::sqrt(sq / 3448), 4.05, 0.02);
  EXPECT_THROW(sfm().sample_mm(std::vector<float>(64, 0.f)), Error);
}

TEST(SurreyModel, ConvertsToCentimetresAndUvToTheRenderersConvention) {
  const std::vector<float> cm = surrey_to_model_cm(sfm().mean_mm());
  EXPECT_FLOAT_EQ(cm[3 * 114 + 2] * 10, sfm().mean_mm()[3 * 114 + 2]);
  const std::vector<float> uv = sfm().uv_obj();
  for (size_t i = 0; i < uv.size(); i += 2) {
    EXPECT_EQ(uv[i], sfm().uv_eos()[i]);
    EXPECT_FLOAT_EQ(uv[i + 1], 1.f - sfm().uv_eos()[i + 1]);
  }
}

TEST(SurreyModel, MissingDirectoryIsAnError) {
  try {
    SurreyModel::load("/nonexistent/sfm");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/sfm"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace headcast::eval
