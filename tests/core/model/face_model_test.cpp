#include "core/model/face_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/common/binary_io.h"
#include "core/common/error.h"

namespace headcast {
namespace {

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

TEST(FaceModel, CountsMatchTheIctModelLight) {
  const auto& m = model();
  EXPECT_EQ(m.num_vertices(), 26719);
  EXPECT_EQ(m.num_identity_modes(), 100);
  EXPECT_EQ(m.num_expressions(), 53);
  EXPECT_EQ(m.num_polygons(), 26384);
  EXPECT_EQ(m.num_triangles(), 52220);
  EXPECT_EQ(m.num_uvs(), 28911);
  EXPECT_EQ(m.geometries().size(), 17u);
  EXPECT_EQ(m.geometries()[kTeeth].key, "teeth");
  EXPECT_EQ(m.expression_names().front(), "browDown_L");
  EXPECT_EQ(m.expression_names().back(), "noseSneer_R");
}

TEST(FaceModel, QuadsAndTrianglesAsInTheReadme) {
  const auto& m = model();
  int quads = 0, tris = 0;
  for (int p = 0; p < m.num_polygons(); ++p) {
    const int n = m.poly_offsets()[p + 1] - m.poly_offsets()[p];
    quads += n == 4;
    tris += n == 3;
  }
  EXPECT_EQ(quads, 25836);
  EXPECT_EQ(tris, 548);
}

TEST(FaceModel, UvSeamsGiveSomeVerticesSeveralUvs) {
  const auto& m = model();
  std::vector<int> uvs_per_vertex(m.num_vertices(), 0);
  for (int v : m.uv_vertex()) ++uvs_per_vertex[v];
  int more_than_one = 0;
  for (int c : uvs_per_vertex) more_than_one += c > 1;
  EXPECT_EQ(more_than_one, 2099);
}

TEST(FaceModel, LandmarksAreOnTheFaceAndAxesAreAsDocumented) {
  const auto& m = model();
  const auto& x = m.neutral();
  for (int v : m.landmark_vertices()) EXPECT_EQ(m.geometry_of_vertex(v), kFace);
  const int nose_tip = m.landmark_vertices()[30];
  EXPECT_EQ(nose_tip, 4857);
  EXPECT_NEAR(x[nose_tip * 3 + 2], 13.07, 0.01);
  // Landmark 37 (right eye outer corner) is on the subject's right, at -x.
  EXPECT_LT(x[m.landmark_vertices()[36] * 3], -4.0);
  // Chin below the nose tip.
  EXPECT_LT(x[m.landmark_vertices()[8] * 3 + 1], x[nose_tip * 3 + 1]);
  // Jaw substitutes differ from the defaults for landmarks 1..7 but not for the chin.
  EXPECT_NE(m.landmark_jaw_substitutes()[0], m.landmark_vertices()[0]);
  EXPECT_EQ(m.landmark_jaw_substitutes()[8], m.landmark_vertices()[8]);
}

TEST(FaceModel, IdentityModeZeroHasTheDocumentedNorm) {
  const auto d = model().identity_mode(0);
  double sq = 0;
  for (float f : d) sq += double(f) * f;
  EXPECT_NEAR(std::sqrt(sq), 61.27, 0.05);  // ict.json identity_mode_norms_cm[0]
}

// The int16 deltas against the original float32 ones from shared/ (when this checkout
// sits beside it, as in CI): the loss must be negligible, measured in millimetres.
TEST(FaceModel, QuantisedDeltasMatchTheFloat32OriginalsToAMicrometre) {
  const std::string src = std::string(HEADCAST_TEST_SHARED_DIR) + "/facemodel/ict/identity.f32";
  if (!std::filesystem::exists(src))
    GTEST_SKIP() << "needs the original float32 ICT deltas at " << src
                 << " (the shared/ folder beside the checkout, as in CI; configure with "
                    "-DHEADCAST_SHARED_DIR=... to point elsewhere)";
  const auto original = read_raw_array<float>(src);
  const auto& m = model();
  const size_t n3 = m.neutral().size();
  double worst_mm = 0;
  for (int k : {0, 1, 50, 99}) {
    const auto d = m.identity_mode(k);
    for (size_t i = 0; i < n3; ++i)
      worst_mm = std::max(worst_mm, 10.0 * std::fabs(double(d[i]) - original[k * n3 + i]));
  }
  std::printf("largest identity quantisation error: %.6f mm\n", worst_mm);
  EXPECT_LT(worst_mm, 0.001);
}

TEST(FaceModel, MissingDirectoryIsAClearError) {
  try {
    FaceModel::load("/nonexistent/ict");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/ict/neutral.f32"), std::string::npos);
  }
}

}  // namespace
}  // namespace headcast
