// encode_glb / write_glb: the GLB container, the glTF JSON, and that every accessor decodes
// back to the export mesh it came from (sparse morph targets included).
#include "core/io/glb_writer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/common/binary_io.h"
#include "core/common/error.h"

namespace headcast {
namespace {

using json = nlohmann::json;

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

const ExportMesh& head() {
  static const ExportMesh m = build_export_mesh(model(), model().neutral());
  return m;
}

uint32_t u32(const std::vector<uint8_t>& b, size_t at) {
  uint32_t v;
  std::memcpy(&v, &b[at], 4);
  return v;
}

struct Glb {
  json gltf;
  std::vector<uint8_t> bin;
};

// Splits a GLB into its JSON and BIN chunks, checking the container on the way.
Glb parse_glb(const std::vector<uint8_t>& b) {
  Glb g;
  EXPECT_GE(b.size(), 28u);
  if (b.size() < 28) return g;
  EXPECT_EQ(u32(b, 0), 0x46546C67u);  // "glTF"
  EXPECT_EQ(u32(b, 4), 2u);
  EXPECT_EQ(u32(b, 8), b.size());
  const uint32_t json_len = u32(b, 12);
  EXPECT_EQ(u32(b, 16), 0x4E4F534Au);  // "JSON"
  EXPECT_EQ(json_len % 4, 0u);
  const size_t bin_at = 20 + size_t(json_len);
  EXPECT_LE(bin_at + 8, b.size());
  if (bin_at + 8 > b.size()) return g;
  const uint32_t bin_len = u32(b, bin_at);
  EXPECT_EQ(u32(b, bin_at + 4), 0x004E4942u);  // "BIN\0"
  EXPECT_EQ(bin_len % 4, 0u);
  EXPECT_EQ(bin_at + 8 + bin_len, b.size());
  g.gltf = json::parse(b.begin() + 20, b.begin() + bin_at);  // trailing spaces are fine
  g.bin.assign(b.begin() + bin_at + 8, b.end());
  return g;
}

size_t view_offset(const Glb& g, int view) {
  return g.gltf["bufferViews"][view].value("byteOffset", size_t(0));
}

// count * components floats of a float accessor, sparse substitution applied.
std::vector<float> read_floats(const Glb& g, int accessor, int components) {
  const json& a = g.gltf["accessors"][accessor];
  EXPECT_EQ(a["componentType"], 5126);
  const size_t count = a["count"];
  std::vector<float> out(count * components, 0.0f);
  if (a.contains("bufferView")) {
    const int view = a["bufferView"];
    const size_t stride = g.gltf["bufferViews"][view].value("byteStride", 4 * components);
    const size_t at = view_offset(g, view) + a.value("byteOffset", size_t(0));
    for (size_t i = 0; i < count; ++i)
      std::memcpy(&out[i * components], &g.bin[at + i * stride], 4 * components);
  }
  if (a.contains("sparse")) {
    const json& s = a["sparse"];
    const size_t n = s["count"];
    const bool shorts = s["indices"]["componentType"] == 5123;
    const size_t ia =
        view_offset(g, s["indices"]["bufferView"]) + s["indices"].value("byteOffset", size_t(0));
    const size_t va =
        view_offset(g, s["values"]["bufferView"]) + s["values"].value("byteOffset", size_t(0));
    uint32_t previous = 0;
    for (size_t i = 0; i < n; ++i) {
      uint32_t index = 0;
      std::memcpy(&index, &g.bin[ia + i * (shorts ? 2 : 4)], shorts ? 2 : 4);
      EXPECT_TRUE(i == 0 || index > previous) << "sparse indices must increase";
      EXPECT_LT(index, count);
      previous = index;
      std::memcpy(&out[index * components], &g.bin[va + i * 4 * components], 4 * components);
    }
  }
  return out;
}

std::vector<uint32_t> read_indices(const Glb& g, int accessor) {
  const json& a = g.gltf["accessors"][accessor];
  const bool shorts = a["componentType"] == 5123;
  const size_t at = view_offset(g, a["bufferView"]) + a.value("byteOffset", size_t(0));
  std::vector<uint32_t> out(a["count"].get<size_t>());
  for (size_t i = 0; i < out.size(); ++i)
    std::memcpy(&out[i], &g.bin[at + i * (shorts ? 2 : 4)], shorts ? 2 : 4);
  return out;
}

void expect_bounds_match(const json& accessor, const std::vector<float>& v) {
  ASSERT_TRUE(accessor.contains("min") && accessor.contains("max"));
  for (int c = 0; c < 3; ++c) {
    float lo = v[c], hi = v[c];
    for (size_t i = c; i < v.size(); i += 3) lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
    EXPECT_EQ(accessor["min"][c].get<double>(), double(lo));  // exactly the float32
    EXPECT_EQ(accessor["max"][c].get<double>(), double(hi));
  }
}

// One triangle with one morph target and one landmark: small enough to pin the whole
// container header and JSON chunk byte for byte.
ExportMesh tiny_mesh() {
  ExportMesh m;
  m.positions = {0, 0, 0, 0.1f, 0, 0, 0, 0.1f, 0};
  m.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  m.uvs = {0, 0, 1, 0, 0, 1};
  ExportPrimitive p;
  p.material = "skin";
  p.indices = {0, 1, 2};
  m.primitives.push_back(p);
  m.morph_targets.push_back({"jawOpen", {0, 0, 0, 0, 0, 0, 0, -0.01f, 0}});
  m.landmarks68 = {{0.f, 0.05f, 0.f}};
  return m;
}

std::string hex(const std::vector<uint8_t>& b, size_t from, size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (size_t i = from; i < from + n && i < b.size(); ++i) {
    if (!out.empty()) out += ' ';
    out += digits[b[i] >> 4];
    out += digits[b[i] & 15];
  }
  return out;
}

// The reference, checked by hand against the glTF 2.0 spec: accessors 0 indices (u16),
// 1-3 POSITION / NORMAL / TEXCOORD_0 (position with min/max, as required), 4 the sparse
// jawOpen target (one index, vertex 2, moved -1 cm in y); buffer views 4-byte aligned.
const char* const kTinyGltf = R"({
 "accessors":[
  {"bufferView":3,"byteOffset":0,"componentType":5123,"count":3,"type":"SCALAR"},
  {"bufferView":0,"byteOffset":0,"componentType":5126,"count":3,"max":[0.10000000149011612,0.10000000149011612,0.0],
   "min":[0.0,0.0,0.0],"type":"VEC3"},
  {"bufferView":1,"byteOffset":0,"componentType":5126,"count":3,"type":"VEC3"},
  {"bufferView":2,"byteOffset":0,"componentType":5126,"count":3,"type":"VEC2"},
  {"componentType":5126,"count":3,"max":[0.0,0.0,0.0],"min":[0.0,-0.009999999776482582,0.0],
   "sparse":{"count":1,"indices":{"bufferView":4,"byteOffset":0,"componentType":5123},
             "values":{"bufferView":5,"byteOffset":0}},"type":"VEC3"}],
 "asset":{"generator":"headcast","version":"2.0"},
 "bufferViews":[
  {"buffer":0,"byteLength":36,"byteOffset":0,"byteStride":12,"target":34962},
  {"buffer":0,"byteLength":36,"byteOffset":36,"byteStride":12,"target":34962},
  {"buffer":0,"byteLength":24,"byteOffset":72,"byteStride":8,"target":34962},
  {"buffer":0,"byteLength":8,"byteOffset":96,"target":34963},
  {"buffer":0,"byteLength":4,"byteOffset":104},
  {"buffer":0,"byteLength":12,"byteOffset":108}],
 "buffers":[{"byteLength":120}],
 "materials":[{"name":"skin","pbrMetallicRoughness":{"baseColorFactor":[1.0,1.0,1.0,1.0],"metallicFactor":0.0,
               "roughnessFactor":0.6}}],
 "meshes":[{"extras":{"targetNames":["jawOpen"]},"name":"head",
            "primitives":[{"attributes":{"NORMAL":2,"POSITION":1,"TEXCOORD_0":3},"indices":0,"material":0,
                           "targets":[{"POSITION":4}]}],"weights":[0.0]}],
 "nodes":[{"extras":{"headcast":{"landmarks68":[[0.0,0.05,0.0]]}},"mesh":0,"name":"head"}],
 "scene":0,"scenes":[{"nodes":[0]}]})";

TEST(ExportGlb, ATinyMeshGivesTheReferenceHeaderAndJson) {
  const std::vector<uint8_t> b = encode_glb(tiny_mesh());
  // Header: "glTF", version 2, total length 1712; JSON chunk of 1564 bytes (space-padded).
  EXPECT_EQ(hex(b, 0, 20), "67 6c 54 46 02 00 00 00 b0 06 00 00 1c 06 00 00 4a 53 4f 4e");
  // BIN chunk: 120 bytes, "BIN\0".
  EXPECT_EQ(hex(b, 20 + 1564, 8), "78 00 00 00 42 49 4e 00");
  const Glb g = parse_glb(b);
  EXPECT_EQ(g.gltf, json::parse(kTinyGltf)) << g.gltf.dump();
  // Positions, normals, uvs (float32 LE), indices 0 1 2 (u16, padded to 4), the sparse
  // index 2 (padded) and its delta (0, -0.01, 0).
  EXPECT_EQ(hex(g.bin, 0, g.bin.size()),
            "00 00 00 00 00 00 00 00 00 00 00 00 cd cc cc 3d 00 00 00 00 00 00 00 00 "
            "00 00 00 00 cd cc cc 3d 00 00 00 00 "
            "00 00 00 00 00 00 00 00 00 00 80 3f 00 00 00 00 00 00 00 00 00 00 80 3f "
            "00 00 00 00 00 00 00 00 00 00 80 3f "
            "00 00 00 00 00 00 00 00 00 00 80 3f 00 00 00 00 00 00 00 00 00 00 80 3f "
            "00 00 01 00 02 00 00 00 "
            "02 00 00 00 "
            "00 00 00 00 0a d7 23 bc 00 00 00 00");
}

TEST(ExportGlb, ContainerAndAlignment) {
  const Glb g = parse_glb(encode_glb(head()));
  EXPECT_EQ(g.gltf["buffers"][0]["byteLength"], g.bin.size());
  for (const auto& v : g.gltf["bufferViews"]) {
    EXPECT_EQ(v.value("byteOffset", size_t(0)) % 4, 0u);
    EXPECT_LE(v.value("byteOffset", size_t(0)) + v["byteLength"].get<size_t>(), g.bin.size());
  }
  for (const auto& a : g.gltf["accessors"]) EXPECT_EQ(a.value("byteOffset", size_t(0)) % 4, 0u);
}

TEST(ExportGlb, SceneNodeMeshAndExtras) {
  const Glb g = parse_glb(encode_glb(head()));
  const json& j = g.gltf;
  EXPECT_EQ(j["asset"]["version"], "2.0");
  EXPECT_EQ(j["asset"]["generator"], "headcast");
  EXPECT_EQ(j["scene"], 0);
  EXPECT_EQ(j["scenes"][0]["nodes"], json::array({0}));
  ASSERT_EQ(j["nodes"].size(), 1u);
  EXPECT_EQ(j["nodes"][0]["mesh"], 0);
  const json& lm = j["nodes"][0]["extras"]["headcast"]["landmarks68"];
  ASSERT_EQ(lm.size(), 68u);
  for (int i = 0; i < 68; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(lm[i][c].get<float>(), head().landmarks68[i][c]);
  const json& mesh = j["meshes"][0];
  ASSERT_EQ(mesh["extras"]["targetNames"].size(), 53u);
  EXPECT_EQ(mesh["extras"]["targetNames"][26], "jawOpen");
  EXPECT_EQ(mesh["weights"], json(std::vector<float>(53, 0.0f)));
  ASSERT_EQ(mesh["primitives"].size(), head().primitives.size());
  ASSERT_EQ(j["materials"].size(), head().primitives.size());
  for (size_t i = 0; i < head().primitives.size(); ++i) {
    const json& m = j["materials"][i];
    EXPECT_EQ(m["name"], head().primitives[i].material);
    EXPECT_EQ(m["pbrMetallicRoughness"]["metallicFactor"], 0.0);
    EXPECT_FALSE(m["pbrMetallicRoughness"].contains("baseColorTexture"));
  }
  EXPECT_FALSE(j.contains("images"));
  // Vertex streams have a stride and a target; sparse data has neither.
  for (int v = 0; v < 3; ++v) {
    EXPECT_EQ(j["bufferViews"][v]["target"], 34962);
    EXPECT_TRUE(j["bufferViews"][v].contains("byteStride"));
  }
  EXPECT_EQ(j["bufferViews"][3]["target"], 34963);
}

TEST(ExportGlb, AttributesIndicesAndMorphTargetsDecodeBack) {
  const ExportMesh& m = head();
  const Glb g = parse_glb(encode_glb(m));
  size_t sparse_values = 0;
  for (size_t p = 0; p < m.primitives.size(); ++p) {
    const json& prim = g.gltf["meshes"][0]["primitives"][p];
    const auto& indices = m.primitives[p].indices;
    const uint32_t first = *std::min_element(indices.begin(), indices.end());
    const auto pos = read_floats(g, prim["attributes"]["POSITION"], 3);
    expect_bounds_match(g.gltf["accessors"][prim["attributes"]["POSITION"].get<int>()], pos);
    const auto nrm = read_floats(g, prim["attributes"]["NORMAL"], 3);
    const auto uv = read_floats(g, prim["attributes"]["TEXCOORD_0"], 2);
    for (size_t i = 0; i < pos.size(); ++i) {
      ASSERT_EQ(pos[i], m.positions[3 * first + i]);
      ASSERT_EQ(nrm[i], m.normals[3 * first + i]);
    }
    for (size_t i = 0; i < uv.size(); ++i) ASSERT_EQ(uv[i], m.uvs[2 * first + i]);
    const auto idx = read_indices(g, prim["indices"]);
    ASSERT_EQ(idx.size(), indices.size());
    for (size_t i = 0; i < idx.size(); ++i) ASSERT_EQ(idx[i] + first, indices[i]);

    ASSERT_EQ(prim["targets"].size(), 53u);
    for (size_t t = 0; t < 53; ++t) {
      const int a = prim["targets"][t]["POSITION"];
      const auto d = read_floats(g, a, 3);
      expect_bounds_match(g.gltf["accessors"][a], d);
      const auto& src = m.morph_targets[t].position_deltas;
      for (size_t i = 0; i < d.size(); ++i) ASSERT_EQ(d[i], src[3 * first + i]) << t;
      if (g.gltf["accessors"][a].contains("sparse"))
        sparse_values += g.gltf["accessors"][a]["sparse"]["count"].get<size_t>();
    }
  }
  std::cout << "[ export   ] sparse morph deltas stored: " << sparse_values << " ("
            << sparse_values / 53 << " per target of " << m.num_vertices() << " vertices)\n";
}

TEST(ExportGlb, EmbedsTexturesAsBufferViewImages) {
  ExportMesh m = head();
  std::vector<uint8_t> png;
  cv::imencode(".png", cv::Mat(16, 16, CV_8UC3, cv::Scalar(90, 120, 200)), png);
  attach_texture(m, "skin", {"image/png", png});
  const Glb g = parse_glb(encode_glb(m));
  const json& j = g.gltf;
  ASSERT_EQ(j["images"].size(), 1u);
  EXPECT_EQ(j["images"][0]["mimeType"], "image/png");
  const int view = j["images"][0]["bufferView"];
  EXPECT_FALSE(j["bufferViews"][view].contains("target"));
  ASSERT_EQ(j["bufferViews"][view]["byteLength"], png.size());
  EXPECT_EQ(0, std::memcmp(&g.bin[view_offset(g, view)], png.data(), png.size()));
  EXPECT_EQ(j["textures"][0]["source"], 0);
  EXPECT_EQ(j["textures"][0]["sampler"], 0);
  EXPECT_EQ(j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"], 0);
  EXPECT_FALSE(j["materials"][1]["pbrMetallicRoughness"].contains("baseColorTexture"));
}

TEST(ExportGlb, WithoutMorphTargetsThereAreNoTargetsOrWeights) {
  ExportOptions o;
  o.include_morph_targets = false;
  const Glb g = parse_glb(encode_glb(build_export_mesh(model(), model().neutral(), o)));
  EXPECT_FALSE(g.gltf["meshes"][0].contains("weights"));
  EXPECT_FALSE(g.gltf["meshes"][0].contains("extras"));
  for (const auto& p : g.gltf["meshes"][0]["primitives"]) EXPECT_FALSE(p.contains("targets"));
}

TEST(ExportGlb, WriteGlbWritesTheEncodedBytesOrThrows) {
  ExportOptions o;
  o.include_morph_targets = false;
  const ExportMesh m = build_export_mesh(model(), model().neutral(), o);
  const auto dir = std::filesystem::temp_directory_path() / "headcast_export_glb_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "head.glb").string();
  write_glb(path, m);
  EXPECT_EQ(read_file_bytes(path), encode_glb(m));
  size_t files = 0;
  for (auto it = std::filesystem::directory_iterator(dir); it != decltype(it)(); ++it) ++files;
  EXPECT_EQ(files, 1u);  // no temporary left behind
  EXPECT_THROW(write_glb((dir / "missing" / "head.glb").string(), m), Error);
  EXPECT_THROW(encode_glb(ExportMesh{}), Error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace headcast
