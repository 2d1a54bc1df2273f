// Round trip through an independent reader: tinygltf (libtinygltf-dev, linked into the
// tests only) must load our GLB with the same vertices, primitives, morph targets and
// textures that the export mesh has.
#include <gtest/gtest.h>

#include "core/io/glb_writer.h"

#ifdef HEADCAST_HAVE_TINYGLTF
#include <tiny_gltf.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#endif

namespace headcast {
namespace {

#ifdef HEADCAST_HAVE_TINYGLTF

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

TEST(ExportTinygltf, LoadsWithTheSameVerticesTargetsAndTextures) {
  ExportMesh m = build_export_mesh(model(), model().neutral());
  std::vector<uint8_t> png, jpeg;
  cv::imencode(".png", cv::Mat(64, 64, CV_8UC3, cv::Scalar(90, 120, 200)), png);
  cv::imencode(".jpg", cv::Mat(64, 64, CV_8UC3, cv::Scalar(80, 110, 190)), jpeg);
  attach_texture(m, "skin", {"image/png", png});
  attach_texture(m, "head", {"image/jpeg", jpeg});
  const std::vector<uint8_t> glb = encode_glb(m);

  tinygltf::TinyGLTF loader;
  tinygltf::Model g;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&g, &err, &warn, glb.data(),
                                          static_cast<unsigned>(glb.size())))
      << err;
  EXPECT_TRUE(err.empty()) << err;
  EXPECT_TRUE(warn.empty()) << warn;

  ASSERT_EQ(g.meshes.size(), 1u);
  ASSERT_EQ(g.nodes.size(), 1u);
  EXPECT_EQ(g.nodes[0].mesh, 0);
  const auto& mesh = g.meshes[0];
  ASSERT_EQ(mesh.primitives.size(), m.primitives.size());
  size_t vertices = 0;
  for (size_t p = 0; p < mesh.primitives.size(); ++p) {
    const auto& prim = mesh.primitives[p];
    const auto& pos = g.accessors[prim.attributes.at("POSITION")];
    vertices += pos.count;
    EXPECT_EQ(g.accessors[prim.attributes.at("NORMAL")].count, pos.count);
    EXPECT_EQ(g.accessors[prim.attributes.at("TEXCOORD_0")].count, pos.count);
    EXPECT_EQ(g.accessors[prim.indices].count, m.primitives[p].indices.size());
    EXPECT_EQ(prim.targets.size(), 53u);
    EXPECT_EQ(g.materials[prim.material].name, m.primitives[p].material);
  }
  EXPECT_EQ(vertices, size_t(m.num_vertices()));  // primitives split the vertices exactly

  ASSERT_TRUE(mesh.extras.Has("targetNames"));
  const auto& names = mesh.extras.Get("targetNames");
  ASSERT_EQ(names.ArrayLen(), 53u);
  for (size_t j = 0; j < 53; ++j)
    EXPECT_EQ(names.Get(int(j)).Get<std::string>(), model().expression_names()[j]);
  EXPECT_EQ(mesh.weights, std::vector<double>(53, 0.0));

  ASSERT_EQ(g.textures.size(), 2u);
  ASSERT_EQ(g.images.size(), 2u);
  EXPECT_EQ(g.images[0].mimeType, "image/png");
  EXPECT_EQ(g.images[1].mimeType, "image/jpeg");
  EXPECT_EQ(g.images[0].width, 64);  // tinygltf decoded the embedded image
  EXPECT_EQ(g.materials[0].pbrMetallicRoughness.baseColorTexture.index, 0);
  EXPECT_EQ(g.materials[1].pbrMetallicRoughness.baseColorTexture.index, 1);

  ASSERT_TRUE(g.nodes[0].extras.Has("headcast"));
  EXPECT_EQ(g.nodes[0].extras.Get("headcast").Get("landmarks68").ArrayLen(), 68u);
}

#else

TEST(ExportTinygltf, LoadsWithTheSameVerticesTargetsAndTextures) {
  FAIL() << "tinygltf was not found when the tests were configured: run scripts/setup.sh "
            "(it installs libtinygltf-dev) and configure again";
}

#endif

}  // namespace
}  // namespace headcast
