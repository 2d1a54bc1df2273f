#include "core/io/glb_writer.h"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <nlohmann/json.hpp>

#include "core/common/binary_io.h"

namespace headcast {
namespace {

using json = nlohmann::json;

constexpr int kUnsignedShort = 5123, kUnsignedInt = 5125, kFloat = 5126;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr int kLinear = 9729, kLinearMipmapLinear = 9987, kClampToEdge = 33071;

// The BIN chunk as a list of blocks, each starting 4-byte aligned (GLB requires it for the
// chunk, glTF for vertex attributes and for every accessor's component size). Blocks that
// the mesh already holds (positions, images) are referenced, not copied, until assembly.
class BinLayout {
 public:
  size_t add(const void* data, size_t size) {
    size_ = align4(size_);
    blocks_.push_back({size_, static_cast<const uint8_t*>(data), size});
    size_ += size;
    return blocks_.back().offset;
  }
  size_t add_owned(std::vector<uint8_t> bytes) {
    owned_.push_back(std::move(bytes));
    return add(owned_.back().data(), owned_.back().size());
  }
  size_t size() const { return align4(size_); }
  void write_to(uint8_t* dst) const {  // dst holds size() zeroed bytes
    for (const auto& b : blocks_) std::memcpy(dst + b.offset, b.data, b.size);
  }
  static size_t align4(size_t n) { return (n + 3) & ~size_t(3); }

 private:
  struct Block { size_t offset; const uint8_t* data; size_t size; };
  std::vector<Block> blocks_;
  std::vector<std::vector<uint8_t>> owned_;  // moving a vector keeps its heap block valid
  size_t size_ = 0;
};

template <typename T>
void append_pod(std::vector<uint8_t>& out, const T& value) {
  const auto* p = reinterpret_cast<const uint8_t*>(&value);
  out.insert(out.end(), p, p + sizeof(T));
}

void pad4(std::vector<uint8_t>& out) { out.resize(BinLayout::align4(out.size()), 0); }

// The double nearest to the float's shortest decimal form, so that hand-read values come
// out as 0.6 rather than 0.6000000238418579. Not for accessor min/max: those must equal
// the stored float32 values exactly, so they go in as double(float).
double tidy(float f) {
  char buf[32];
  const char* end = std::to_chars(buf, buf + sizeof buf, f).ptr;
  double d = f;
  std::from_chars(buf, end, d);
  return d;
}

// Component-wise min and max of `count` VEC3s (required on every POSITION accessor).
void vec3_bounds(const float* v, size_t count, json& accessor) {
  float lo[3] = {v[0], v[1], v[2]}, hi[3] = {v[0], v[1], v[2]};
  for (size_t i = 1; i < count; ++i)
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], v[3 * i + c]);
      hi[c] = std::max(hi[c], v[3 * i + c]);
    }
  accessor["min"] = {lo[0], lo[1], lo[2]};
  accessor["max"] = {hi[0], hi[1], hi[2]};
}

class GlbBuilder {
 public:
  explicit GlbBuilder(const ExportMesh& mesh) : mesh_(mesh) {}
  std::vector<uint8_t> build();

 private:
  int add_view(size_t offset, size_t length, int target = 0, int stride = 0);
  int add_accessor(json accessor) {
    gltf_["accessors"].push_back(std::move(accessor));
    return static_cast<int>(gltf_["accessors"].size()) - 1;
  }
  json primitive(const ExportPrimitive& p, size_t index);
  json morph_targets(uint32_t first, uint32_t count);
  json material(const ExportPrimitive& p) const;
  std::vector<uint8_t> container() const;

  const ExportMesh& mesh_;
  json gltf_;
  BinLayout bin_;
  int position_view_ = -1, normal_view_ = -1, uv_view_ = -1, index_view_ = -1;
  // Bytes gathered while the primitives are built; accessors record offsets into them,
  // and each becomes one buffer view (created on first use, placed in the BIN at the end).
  std::vector<uint8_t> index_bytes_, sparse_index_bytes_, sparse_value_bytes_;
  int sparse_index_view_ = -1, sparse_value_view_ = -1;
};

int GlbBuilder::add_view(size_t offset, size_t length, int target, int stride) {
  json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
  if (target) v["target"] = target;
  if (stride) v["byteStride"] = stride;
  gltf_["bufferViews"].push_back(std::move(v));
  return static_cast<int>(gltf_["bufferViews"].size()) - 1;
}

// Indices and attributes over the primitive's own vertex range [first, first + count).
json GlbBuilder::primitive(const ExportPrimitive& p, size_t index) {
  const auto [lo, hi] = std::minmax_element(p.indices.begin(), p.indices.end());
  const uint32_t first = *lo, count = *hi - *lo + 1;

  // UNSIGNED_SHORT where the rebased indices fit (65535 itself is reserved for restart).
  const bool shorts = count <= 65535;
  const size_t offset = index_bytes_.size();
  for (uint32_t i : p.indices) {
    if (shorts) append_pod(index_bytes_, uint16_t(i - first));
    else append_pod(index_bytes_, uint32_t(i - first));
  }
  pad4(index_bytes_);
  const int indices = add_accessor({{"bufferView", index_view_}, {"byteOffset", offset},
                                    {"componentType", shorts ? kUnsignedShort : kUnsignedInt},
                                    {"count", p.indices.size()}, {"type", "SCALAR"}});
  json pos = {{"bufferView", position_view_}, {"byteOffset", size_t(first) * 12},
              {"componentType", kFloat}, {"count", count}, {"type", "VEC3"}};
  vec3_bounds(&mesh_.positions[3 * size_t(first)], count, pos);
  json out = {
      {"attributes",
       {{"POSITION", add_accessor(std::move(pos))},
        {"NORMAL", add_accessor({{"bufferView", normal_view_}, {"byteOffset", size_t(first) * 12},
                                 {"componentType", kFloat}, {"count", count}, {"type", "VEC3"}})},
        {"TEXCOORD_0", add_accessor({{"bufferView", uv_view_}, {"byteOffset", size_t(first) * 8},
                                     {"componentType", kFloat}, {"count", count},
                                     {"type", "VEC2"}})}}},
      {"indices", indices},
      {"material", index}};
  if (!mesh_.morph_targets.empty()) out["targets"] = morph_targets(first, count);
  return out;
}

// One sparse POSITION accessor per target: only the non-zero deltas of the range are
// stored (indices relative to the range, strictly increasing, as the spec requires).
json GlbBuilder::morph_targets(uint32_t first, uint32_t count) {
  json targets = json::array();
  int zero_accessor = -1;  // shared by the targets that do not move this primitive
  std::vector<uint32_t> moved;
  for (const auto& t : mesh_.morph_targets) {
    const float* d = &t.position_deltas[3 * size_t(first)];
    moved.clear();
    for (uint32_t k = 0; k < count; ++k)
      if (d[3 * k] != 0.0f || d[3 * k + 1] != 0.0f || d[3 * k + 2] != 0.0f) moved.push_back(k);
    if (moved.empty()) {
      // No bufferView and no sparse: the accessor is all zeros by definition.
      if (zero_accessor < 0)
        zero_accessor = add_accessor({{"componentType", kFloat}, {"count", count},
                                      {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {0, 0, 0}}});
      targets.push_back({{"POSITION", zero_accessor}});
      continue;
    }
    if (sparse_index_view_ < 0) {
      sparse_index_view_ = add_view(0, 0);  // no target: sparse data is not a vertex stream
      sparse_value_view_ = add_view(0, 0);
    }
    const bool shorts = count <= 65536;  // sparse indices are < count; no restart rule
    const size_t index_offset = sparse_index_bytes_.size();
    const size_t value_offset = sparse_value_bytes_.size();
    // The bounds cover the implicit zeros too, unless every vertex of the range moves.
    const bool all_move = moved.size() == count;
    float lo[3], hi[3];
    for (int c = 0; c < 3; ++c) lo[c] = hi[c] = all_move ? d[c] : 0.0f;
    sparse_value_bytes_.resize(value_offset + moved.size() * 12);
    uint8_t* values = sparse_value_bytes_.data() + value_offset;
    for (size_t i = 0; i < moved.size(); ++i) {
      const uint32_t k = moved[i];
      if (shorts) append_pod(sparse_index_bytes_, uint16_t(k));
      else append_pod(sparse_index_bytes_, k);
      std::memcpy(values + 12 * i, d + 3 * k, 12);
      for (int c = 0; c < 3; ++c) {
        lo[c] = std::min(lo[c], d[3 * k + c]);
        hi[c] = std::max(hi[c], d[3 * k + c]);
      }
    }
    pad4(sparse_index_bytes_);
    json sparse = {
        {"count", moved.size()},
        {"indices", {{"bufferView", sparse_index_view_}, {"byteOffset", index_offset},
                     {"componentType", shorts ? kUnsignedShort : kUnsignedInt}}},
        {"values", {{"bufferView", sparse_value_view_}, {"byteOffset", value_offset}}}};
    targets.push_back(
        {{"POSITION", add_accessor({{"componentType", kFloat}, {"count", count},
                                    {"type", "VEC3"}, {"min", {lo[0], lo[1], lo[2]}},
                                    {"max", {hi[0], hi[1], hi[2]}}, {"sparse", sparse}})}});
  }
  return targets;
}

json GlbBuilder::material(const ExportPrimitive& p) const {
  const float* c = p.base_color;
  json pbr = {{"baseColorFactor", {tidy(c[0]), tidy(c[1]), tidy(c[2]), tidy(c[3])}},
              {"metallicFactor", 0.0},  // skin, teeth and eyes are dielectrics
              {"roughnessFactor", tidy(p.roughness)}};
  if (p.texture >= 0) pbr["baseColorTexture"] = {{"index", p.texture}};
  json m = {{"name", p.material}, {"pbrMetallicRoughness", pbr}};
  if (p.double_sided) m["doubleSided"] = true;
  if (p.alpha_mode == AlphaMode::kMask) {
    m["alphaMode"] = "MASK";
    m["alphaCutoff"] = tidy(p.alpha_cutoff);
  } else if (p.alpha_mode == AlphaMode::kBlend || p.base_color[3] < 1.0f) {
    m["alphaMode"] = "BLEND";
  }
  return m;
}

std::vector<uint8_t> GlbBuilder::build() {
  const auto& m = mesh_;
  const size_t n = m.positions.size() / 3;
  gltf_["asset"] = {{"version", "2.0"}, {"generator", "headcast"}};
  gltf_["bufferViews"] = json::array();
  gltf_["accessors"] = json::array();

  // The index and sparse views get their offsets and lengths once their bytes are gathered.
  position_view_ = add_view(bin_.add(m.positions.data(), n * 12), n * 12, kArrayBuffer, 12);
  normal_view_ = add_view(bin_.add(m.normals.data(), n * 12), n * 12, kArrayBuffer, 12);
  uv_view_ = add_view(bin_.add(m.uvs.data(), n * 8), n * 8, kArrayBuffer, 8);
  index_view_ = add_view(0, 0, kElementArrayBuffer);
  json prims = json::array(), materials = json::array();
  for (size_t i = 0; i < m.primitives.size(); ++i) {
    prims.push_back(primitive(m.primitives[i], i));
    materials.push_back(material(m.primitives[i]));
  }
  const auto place = [&](int view, std::vector<uint8_t>& bytes) {
    const size_t length = bytes.size();
    gltf_["bufferViews"][view]["byteOffset"] = bin_.add_owned(std::move(bytes));
    gltf_["bufferViews"][view]["byteLength"] = length;
  };
  place(index_view_, index_bytes_);
  if (sparse_index_view_ >= 0) {
    place(sparse_index_view_, sparse_index_bytes_);
    place(sparse_value_view_, sparse_value_bytes_);
  }

  json mesh = {{"name", "head"}, {"primitives", std::move(prims)}};
  if (!m.morph_targets.empty()) {
    json names = json::array();
    for (const auto& t : m.morph_targets) names.push_back(t.name);
    mesh["weights"] = std::vector<float>(m.morph_targets.size(), 0.0f);
    mesh["extras"] = {{"targetNames", names}};
  }
  json node = {{"name", "head"}, {"mesh", 0}};
  for (const auto& l : m.landmarks68)
    node["extras"]["headcast"]["landmarks68"].push_back({tidy(l[0]), tidy(l[1]), tidy(l[2])});
  gltf_["meshes"] = {mesh};
  gltf_["nodes"] = {node};
  gltf_["scenes"] = {{{"nodes", {0}}}};
  gltf_["scene"] = 0;
  gltf_["materials"] = std::move(materials);

  if (!m.textures.empty()) {
    // Clamp: every UV lies inside its tile, and repeating would bleed the opposite edge.
    gltf_["samplers"] = {{{"magFilter", kLinear}, {"minFilter", kLinearMipmapLinear},
                          {"wrapS", kClampToEdge}, {"wrapT", kClampToEdge}}};
    for (size_t i = 0; i < m.textures.size(); ++i) {
      const auto& t = m.textures[i];
      const int view = add_view(bin_.add(t.bytes.data(), t.bytes.size()), t.bytes.size());
      gltf_["images"].push_back({{"bufferView", view}, {"mimeType", t.mime}});
      gltf_["textures"].push_back({{"sampler", 0}, {"source", i}});
    }
  }
  gltf_["buffers"] = {{{"byteLength", bin_.size()}}};
  return container();
}

// GLB 2.0: 12-byte header, then a JSON chunk (padded with spaces) and a BIN chunk (padded
// with zeros), each chunk's length a multiple of 4.
std::vector<uint8_t> GlbBuilder::container() const {
  const std::string text = gltf_.dump();
  const size_t json_len = BinLayout::align4(text.size()), bin_len = bin_.size();
  const size_t total = 12 + 8 + json_len + 8 + bin_len;
  std::vector<uint8_t> out;
  out.reserve(total);
  append_pod(out, uint32_t(0x46546C67));  // "glTF"
  append_pod(out, uint32_t(2));
  append_pod(out, uint32_t(total));
  append_pod(out, uint32_t(json_len));
  append_pod(out, uint32_t(0x4E4F534A));  // "JSON"
  out.insert(out.end(), text.begin(), text.end());
  out.resize(20 + json_len, ' ');
  append_pod(out, uint32_t(bin_len));
  append_pod(out, uint32_t(0x004E4942));  // "BIN\0"
  out.resize(total, 0);
  bin_.write_to(out.data() + 28 + json_len);
  return out;
}

}  // namespace

std::vector<uint8_t> encode_glb(const ExportMesh& mesh) {
  check_export_mesh(mesh);
  return GlbBuilder(mesh).build();
}

void write_glb(const std::string& path, const ExportMesh& mesh) {
  const std::vector<uint8_t> bytes = encode_glb(mesh);
  write_file_atomic(path, bytes.data(), bytes.size());
}

}  // namespace headcast
