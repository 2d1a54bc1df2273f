// write_obj: the OBJ, MTL and texture files, re-read as text.
#include "core/io/obj_writer.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/common/binary_io.h"
#include "core/common/error.h"

namespace headcast {
namespace {

namespace fs = std::filesystem;

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

class ExportObj : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("headcast_export_obj_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    ExportOptions o;
    o.include_morph_targets = false;
    mesh_ = build_export_mesh(model(), model().neutral(), o);
    jpeg_ = {0xFF, 0xD8, 0xFF, 0xE0, 1, 2, 3};  // only the signature matters here
    attach_texture(mesh_, "skin", {"image/jpeg", jpeg_});
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  ExportMesh mesh_;
  std::vector<uint8_t> jpeg_;
};

TEST_F(ExportObj, WritesObjMtlAndTextureThatReadBack) {
  write_obj((dir_ / "head.obj").string(), mesh_);
  std::map<std::string, size_t> count;
  std::set<std::string> used_materials;
  std::string mtllib;
  size_t max_v = 0, max_vt = 0;
  for (const auto& l : lines_of(dir_ / "head.obj")) {
    std::istringstream s(l);
    std::string tag;
    s >> tag;
    ++count[tag];
    if (tag == "mtllib") s >> mtllib;
    if (tag == "usemtl") used_materials.insert(l.substr(7));
    if (tag != "f") continue;
    for (std::string corner; s >> corner;) {
      size_t v = 0, vt = 0, vn = 0;
      char slash1 = 0, slash2 = 0;
      std::istringstream c(corner);
      ASSERT_TRUE(c >> v >> slash1 >> vt >> slash2 >> vn) << l;
      ASSERT_EQ(vt, vn);  // one vt and vn per export vertex
      max_v = std::max(max_v, v), max_vt = std::max(max_vt, vt);
    }
  }
  // Positions are welded per model vertex: all but the 760 of the six dropped layers.
  EXPECT_EQ(count["v"], 26719u - 2 * (204 + 24 + 152));
  EXPECT_EQ(count["vt"], size_t(mesh_.num_vertices()));
  EXPECT_EQ(count["vn"], size_t(mesh_.num_vertices()));
  size_t triangles = 0;
  for (const auto& p : mesh_.primitives) triangles += p.indices.size() / 3;
  EXPECT_EQ(count["f"], triangles);
  EXPECT_EQ(max_v, count["v"]);
  EXPECT_EQ(max_vt, count["vt"]);
  EXPECT_EQ(used_materials.size(), mesh_.primitives.size());
  EXPECT_EQ(mtllib, "head.mtl");

  std::set<std::string> defined;
  std::string map_kd;
  for (const auto& l : lines_of(dir_ / "head.mtl")) {
    if (l.rfind("newmtl ", 0) == 0) defined.insert(l.substr(7));
    if (l.rfind("map_Kd ", 0) == 0) map_kd = l.substr(7);
  }
  EXPECT_EQ(defined, used_materials);
  EXPECT_EQ(map_kd, "head_tex0.jpg");
  EXPECT_EQ(read_file_bytes((dir_ / map_kd).string()), jpeg_);
}

TEST_F(ExportObj, PositionsAreMetresAndUvsAreBackToVUp) {
  write_obj((dir_ / "head.obj").string(), mesh_);
  const auto lines = lines_of(dir_ / "head.obj");
  EXPECT_NE(lines[1].find("metres"), std::string::npos) << lines[1];
  for (const auto& l : lines) {
    std::istringstream s(l);
    std::string tag;
    float a = 0, b = 0, c = 0;
    s >> tag >> a >> b >> c;
    if (tag == "v") {
      ASSERT_LT(std::max({std::fabs(a), std::fabs(b), std::fabs(c)}), 0.25f);
    }
    if (tag == "vt") {
      ASSERT_EQ(b, 1.0f - mesh_.uvs[1]) << "first vt";
      break;
    }
  }
}

TEST_F(ExportObj, ErrorsNameTheProblem) {
  EXPECT_THROW(write_obj((dir_ / "no" / "such" / "head.obj").string(), mesh_), Error);
  EXPECT_THROW(write_obj((dir_ / "head.obj").string(), ExportMesh{}), Error);
  EXPECT_THROW(write_obj((dir_ / "").string(), mesh_), Error);
}

}  // namespace
}  // namespace headcast
