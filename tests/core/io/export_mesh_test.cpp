// build_export_mesh: which parts, vertices, UVs, normals, primitives, morph targets and
// landmarks end up in the export, and the errors a caller can cause.
#include "core/io/mesh_export.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "core/common/error.h"

namespace headcast {
namespace {

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

const ExportMesh& neutral_export() {
  static const ExportMesh m = build_export_mesh(model(), model().neutral());
  return m;
}

const float* normal(const ExportMesh& m, int k) { return &m.normals[3 * size_t(k)]; }

// The export vertex of model vertex v (its first one, if a seam splits it).
int export_of_vertex(const ExportMesh& m, int v) {
  for (int k = 0; k < m.num_vertices(); ++k)
    if (m.export_to_model_vertex[k] == v) return k;
  ADD_FAILURE() << "model vertex " << v << " is not exported";
  return 0;
}

TEST(ExportMesh, DefaultPartsDropOnlyTheSeeThroughEyeLayers) {
  const auto parts = default_export_parts();
  const std::set<int> kept(parts.begin(), parts.end());
  EXPECT_EQ(kept.size(), 11u);
  for (int g : {kLacrimalLeft, kLacrimalRight, kEyeBlendLeft, kEyeBlendRight,
                kEyeOcclusionLeft, kEyeOcclusionRight})
    EXPECT_EQ(kept.count(g), 0u) << model().geometries()[g].key;
}

TEST(ExportMesh, OneVertexPerUvOfTheKeptParts) {
  const auto& m = neutral_export();
  size_t uvs = 0;
  for (int g : default_export_parts())
    uvs += model().geometries()[g].uv_last - model().geometries()[g].uv_first + 1;
  EXPECT_EQ(m.num_vertices(), 28151);
  EXPECT_EQ(size_t(m.num_vertices()), uvs);
  ASSERT_EQ(m.export_to_model_uv.size(), uvs);
  ASSERT_EQ(m.export_to_model_vertex.size(), uvs);
  for (int k = 0; k < m.num_vertices(); ++k) {
    const int uv = m.export_to_model_uv[k], v = m.export_to_model_vertex[k];
    ASSERT_EQ(model().uv_vertex()[uv], v);
    for (int c = 0; c < 3; ++c)  // centimetres -> metres
      ASSERT_FLOAT_EQ(m.positions[3 * k + c], model().neutral()[3 * v + c] * 0.01f);
  }
}

TEST(ExportMesh, UvsAreTheFractionInTheirTileWithVDown) {
  EXPECT_FLOAT_EQ(gltf_uv(0.3f, 0.9f)[0], 0.3f);
  EXPECT_FLOAT_EQ(gltf_uv(0.3f, 0.9f)[1], 0.1f);
  EXPECT_FLOAT_EQ(gltf_uv(1.25f, 0.25f)[0], 0.25f);  // head/neck tile 1
  EXPECT_FLOAT_EQ(gltf_uv(1.25f, 0.25f)[1], 0.75f);
  EXPECT_NEAR(gltf_uv(6.75f, 0.5f)[0], 0.75f, 1e-6);  // eyelashes tile 6
  const auto& m = neutral_export();
  for (int k = 0; k < m.num_vertices(); ++k) {
    const int uv = m.export_to_model_uv[k];
    const float u = model().uv()[2 * uv], v = model().uv()[2 * uv + 1];
    ASSERT_NEAR(m.uvs[2 * k], u - std::floor(u), 1e-6);
    ASSERT_NEAR(m.uvs[2 * k + 1], 1.0f - v, 1e-6);
    ASSERT_GT(m.uvs[2 * k], 0.0f);
    ASSERT_LT(m.uvs[2 * k], 1.0f);
  }
}

TEST(ExportMesh, OnePrimitivePerMaterialOverItsOwnVertexRange) {
  const auto& m = neutral_export();
  const std::vector<std::string> expected = {"skin", "head", "gums_tongue", "teeth", "eyes",
                                             "eyelashes"};
  ASSERT_EQ(m.primitives.size(), expected.size());
  size_t triangles = 0;
  uint32_t next_first = 0;
  for (size_t i = 0; i < expected.size(); ++i) {
    const auto& p = m.primitives[i];
    EXPECT_EQ(p.material, expected[i]);
    EXPECT_EQ(p.texture, -1);
    ASSERT_EQ(p.indices.size() % 3, 0u);
    triangles += p.indices.size() / 3;
    // Ranges follow each other without overlap, so per-primitive accessors stay small.
    const std::set<uint32_t> used(p.indices.begin(), p.indices.end());
    EXPECT_EQ(*used.begin(), next_first) << p.material;
    EXPECT_EQ(*used.rbegin() - *used.begin() + 1, used.size()) << p.material;
    next_first = *used.rbegin() + 1;
  }
  EXPECT_EQ(next_first, uint32_t(m.num_vertices()));
  EXPECT_EQ(m.primitives[0].indices.size() / 3, 2u * 9230);  // the face: 9230 quads
  EXPECT_EQ(triangles, 52220u - 2 * (2 * 163 + 2 * 15 + 2 * 128));  // all but the 6 layers
  EXPECT_TRUE(m.primitives[5].double_sided);
}

TEST(ExportMesh, NormalsAreUnitAndPointOutward) {
  const auto& m = neutral_export();
  for (int k = 0; k < m.num_vertices(); ++k) {
    const float* n = normal(m, k);
    ASSERT_NEAR(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1.0f, 1e-5) << k;
  }
  const int nose_tip = model().landmark_vertices()[30];
  EXPECT_GT(normal(m, export_of_vertex(m, nose_tip))[2], 0.8f);
  // The crown (highest skin vertex) faces up, the back of the head faces back.
  int crown = 0, back = 0;
  const auto& x = model().neutral();
  for (int v = 0; v <= model().geometries()[kHeadNeck].v_last; ++v) {
    if (x[3 * v + 1] > x[3 * crown + 1]) crown = v;
    if (x[3 * v + 2] < x[3 * back + 2]) back = v;
  }
  EXPECT_GT(normal(m, export_of_vertex(m, crown))[1], 0.8f);
  EXPECT_LT(normal(m, export_of_vertex(m, back))[2], -0.8f);
  // The front of the left eyeball (its vertex furthest forward) faces forward.
  int cornea = model().geometries()[kEyeballLeft].v_first;
  for (int v = cornea; v <= model().geometries()[kEyeballLeft].v_last; ++v)
    if (x[3 * v + 2] > x[3 * cornea + 2]) cornea = v;
  EXPECT_GT(normal(m, export_of_vertex(m, cornea))[2], 0.8f);
}

TEST(ExportMesh, UvSeamsDoNotSplitNormals) {
  const auto& m = neutral_export();
  std::vector<int> first(model().num_vertices(), -1);
  int split = 0;
  for (int k = 0; k < m.num_vertices(); ++k) {
    int& f = first[m.export_to_model_vertex[k]];
    if (f < 0) { f = k; continue; }
    ++split;
    for (int c = 0; c < 3; ++c) ASSERT_EQ(normal(m, k)[c], normal(m, f)[c]);
  }
  EXPECT_GT(split, 2000);  // ~2099 seam vertices in the model
}

TEST(ExportMesh, MorphTargetsAreTheExpressionsInMetres) {
  const auto& m = neutral_export();
  ASSERT_EQ(m.morph_targets.size(), 53u);
  const int jaw_open = 26;  // alphabetical, as in expression_names.txt
  ASSERT_EQ(model().expression_names()[jaw_open], "jawOpen");
  for (size_t j = 0; j < m.morph_targets.size(); ++j)
    EXPECT_EQ(m.morph_targets[j].name, model().expression_names()[j]);
  const auto d = model().expression_shape(jaw_open);
  const auto& t = m.morph_targets[jaw_open].position_deltas;
  ASSERT_EQ(t.size(), size_t(m.num_vertices()) * 3);
  float largest = 0;
  for (int k = 0; k < m.num_vertices(); ++k) {
    const int v = m.export_to_model_vertex[k];
    const float* dv = &d[3 * size_t(v)];
    const float cm = std::max({std::fabs(dv[0]), std::fabs(dv[1]), std::fabs(dv[2])});
    for (int c = 0; c < 3; ++c) {
      // Deltas under 10 µm are stored as zero, all others as they are.
      const float expected = cm * 0.01f < 1e-5f ? 0.0f : d[3 * v + c] * 0.01f;
      ASSERT_FLOAT_EQ(t[3 * k + c], expected) << k;
    }
    const float* e = &t[3 * size_t(k)];
    largest = std::max(largest, std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]));
  }
  EXPECT_NEAR(largest, 0.042f, 0.001f);  // jawOpen moves the chin 42.0 mm (data README)
}

TEST(ExportMesh, MorphTargetsAndLandmarksAreOptionalOrAsTheModelHasThem) {
  ExportOptions o;
  o.include_morph_targets = false;
  const ExportMesh m = build_export_mesh(model(), model().neutral(), o);
  EXPECT_TRUE(m.morph_targets.empty());
  ASSERT_EQ(m.landmarks68.size(), 68u);
  const auto& nose = m.landmarks68[30];
  EXPECT_NEAR(nose[0], 0.0f, 1e-4);
  EXPECT_NEAR(nose[1], 0.0041f, 1e-4);
  EXPECT_NEAR(nose[2], 0.1307f, 1e-4);
}

TEST(ExportMesh, ChosenPartsOnly) {
  ExportOptions o;
  o.parts = {kFace};
  o.include_morph_targets = false;
  const ExportMesh m = build_export_mesh(model(), model().neutral(), o);
  ASSERT_EQ(m.primitives.size(), 1u);
  EXPECT_EQ(m.primitives[0].material, "skin");
  EXPECT_EQ(m.num_vertices(), 9547);
  // Asking for a see-through layer gives it a blended material.
  o.parts = {kLacrimalLeft};
  const ExportMesh tear = build_export_mesh(model(), model().neutral(), o);
  ASSERT_EQ(tear.primitives.size(), 1u);
  EXPECT_LT(tear.primitives[0].base_color[3], 1.0f);
}

TEST(ExportMesh, AttachTextureMakesTheMaterialWhite) {
  ExportOptions o;
  o.include_morph_targets = false;
  ExportMesh m = build_export_mesh(model(), model().neutral(), o);
  const std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 0};
  EXPECT_EQ(attach_texture(m, "skin", {"image/png", png}), 0);
  EXPECT_EQ(m.primitives[0].texture, 0);
  EXPECT_EQ(m.primitives[0].base_color[0], 1.0f);
  EXPECT_EQ(m.primitives[1].texture, -1);
  EXPECT_THROW(attach_texture(m, "hair", {"image/png", png}), Error);
  EXPECT_THROW(attach_texture(m, "head", {"image/jpeg", png}), Error);  // bytes are a PNG
  EXPECT_THROW(attach_texture(m, "head", {"image/gif", png}), Error);
  EXPECT_EQ(m.textures.size(), 1u);
}

TEST(ExportMesh, BadInputIsAnError) {
  std::vector<float> x = model().neutral();
  x.pop_back();
  EXPECT_THROW(build_export_mesh(model(), x), Error);
  x = model().neutral();
  x[1234] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(build_export_mesh(model(), x), Error);
  ExportOptions o;
  o.parts = {kFace, 17};
  EXPECT_THROW(build_export_mesh(model(), model().neutral(), o), Error);
  o.parts = {-1};
  EXPECT_THROW(build_export_mesh(model(), model().neutral(), o), Error);
  EXPECT_THROW(check_export_mesh(ExportMesh{}), Error);
  ExportMesh bad = neutral_export();
  bad.primitives[2].indices[0] = uint32_t(bad.num_vertices());
  EXPECT_THROW(check_export_mesh(bad), Error);
}

}  // namespace
}  // namespace headcast
