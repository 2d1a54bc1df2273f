#include "core/model/mesh_regions.h"

#include <gtest/gtest.h>

#include "core/model/face_model.h"

namespace headcast {
namespace {

struct RegionsFixture : ::testing::Test {
  static void SetUpTestSuite() {
    model = new FaceModel(FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict"));
    regions = new MeshRegions(compute_mesh_regions(*model));
  }
  static void TearDownTestSuite() {
    delete regions;
    delete model;
  }
  static int count_with(uint8_t a, uint8_t b) {
    int n = 0;
    for (uint8_t l : regions->labels) n += (l & a) && (l & b);
    return n;
  }
  static FaceModel* model;
  static MeshRegions* regions;
};
FaceModel* RegionsFixture::model = nullptr;
MeshRegions* RegionsFixture::regions = nullptr;

TEST_F(RegionsFixture, EachFeatureLandmarkIsInItsRegion) {
  const auto& lm = model->landmark_vertices();
  for (int i = 17; i < 27; ++i) EXPECT_TRUE(regions->labels[lm[i]] & kRegionEyes) << "brow " << i + 1;
  for (int i = 36; i < 48; ++i) EXPECT_TRUE(regions->labels[lm[i]] & kRegionEyes) << "eye " << i + 1;
  for (int i = 27; i < 36; ++i) EXPECT_TRUE(regions->labels[lm[i]] & kRegionNose) << "nose " << i + 1;
  for (int i = 48; i < 68; ++i) EXPECT_TRUE(regions->labels[lm[i]] & kRegionMouth) << "lip " << i + 1;
  for (int i = 0; i < 68; ++i) EXPECT_TRUE(regions->labels[lm[i]] & kRegionRest) << i + 1;
}

TEST_F(RegionsFixture, NoseOverlapsEyesAndMouthButEyesAndMouthDoNotTouch) {
  EXPECT_GT(count_with(kRegionNose, kRegionEyes), 20);
  EXPECT_GT(count_with(kRegionNose, kRegionMouth), 20);
  EXPECT_EQ(count_with(kRegionEyes, kRegionMouth), 0);
}

TEST_F(RegionsFixture, RegionsAreCompactAndSized) {
  const auto& x = model->neutral();
  // The nose region stays between the eyes' outer corners and above the mouth corners.
  const float eye_outer_r = x[3 * model->landmark_vertices()[36]];
  const float eye_outer_l = x[3 * model->landmark_vertices()[45]];
  for (int v : regions->of(Region::kNose)) {
    EXPECT_GT(x[3 * v], eye_outer_r);
    EXPECT_LT(x[3 * v], eye_outer_l);
  }
  // Sizes: each feature region is a sizeable, but minor, part of the face.
  const size_t rest = regions->of(Region::kRest).size();
  EXPECT_GT(rest, 6000u);
  for (Region r : {Region::kNose, Region::kEyes, Region::kMouth}) {
    EXPECT_GT(regions->of(r).size(), 150u) << region_name(r);
  }
  // Unused vertices exist (back of the head, ears, neck) and carry no label.
  int unused = 0;
  for (uint8_t l : regions->labels) unused += l == 0;
  EXPECT_GT(unused, 1000);
  EXPECT_EQ(regions->labels[model->geometries()[kHeadNeck].v_first], 0);
}

// FNV-1a of the labels: one number that changes with any vertex's regions.
uint64_t fnv1a(const std::vector<uint8_t>& bytes) {
  uint64_t h = 1469598103934665603ull;
  for (uint8_t b : bytes) h = (h ^ b) * 1099511628211ull;
  return h;
}

// The regions of the shipped model, fixed: the database's region images, the blending and
// everything tuned on them depend on exactly these vertices. A deliberate change of the
// region rules updates these numbers (and re-measures docs/EVALUATION.md).
TEST_F(RegionsFixture, LabelsMatchTheReference) {
  EXPECT_EQ(regions->of(Region::kRest).size(), 6706u);  // the ICT narrow face area
  EXPECT_EQ(regions->of(Region::kNose).size(), 784u);
  EXPECT_EQ(regions->of(Region::kEyes).size(), 7695u);
  EXPECT_EQ(regions->of(Region::kMouth).size(), 10729u);
  EXPECT_EQ(fnv1a(regions->labels), 1319598401710525260ull);
  // Computed twice, the same (no hidden state).
  EXPECT_EQ(compute_mesh_regions(*model).labels, regions->labels);
}

}  // namespace
}  // namespace headcast
