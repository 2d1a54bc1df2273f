#include "core/io/mesh_export.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <tuple>

#include "core/common/error.h"
#include "core/io/material_names.h"

namespace headcast {
namespace {

constexpr float kCmToM = 0.01f;

// One primitive (material) per group of sub-geometries. Colours are the untextured look,
// given in sRGB as one would pick them and converted to linear for baseColorFactor.
struct MaterialGroup {
  const char* name;
  float srgb[3];
  float alpha, roughness;
  bool double_sided;
};

// Ordered as the sub-geometries are, so that numbering export vertices group by group and
// by uv index inside a group gives every primitive one contiguous vertex range (the GLB
// writer then gives each primitive only its own vertices).
const MaterialGroup kGroups[] = {
    {kSkinMaterial, {0.80f, 0.62f, 0.52f}, 1.0f, 0.6f, false},         // face, texture tile 0
    {kHeadMaterial, {0.80f, 0.62f, 0.52f}, 1.0f, 0.6f, false},         // head/neck + sockets, tile 1
    {"gums_tongue", {0.78f, 0.42f, 0.45f}, 1.0f, 0.45f, false},
    {"teeth", {0.92f, 0.89f, 0.80f}, 1.0f, 0.35f, false},
    {kEyesMaterial, {0.93f, 0.93f, 0.91f}, 1.0f, 0.15f, false},        // sclera + iris
    {"lacrimal_fluid", {1.0f, 1.0f, 1.0f}, 0.2f, 0.05f, false},  // only when asked for:
    {"eye_blend", {0.80f, 0.62f, 0.52f}, 0.5f, 0.6f, false},     // these three need
    {"eye_occlusion", {0.30f, 0.25f, 0.22f}, 0.35f, 0.6f, false},// blending (alpha < 1)
    {"eyelashes", {0.10f, 0.08f, 0.07f}, 1.0f, 0.8f, true},      // open strips
};
constexpr int kNumGroups = sizeof(kGroups) / sizeof(kGroups[0]);

int group_of_geometry(int g) {
  switch (g) {
    case kFace: return 0;
    case kHeadNeck: case kMouthSocket: case kEyeSocketLeft: case kEyeSocketRight: return 1;
    case kGumsTongue: return 2;
    case kTeeth: return 3;
    case kEyeballLeft: case kEyeballRight: return 4;
    case kLacrimalLeft: case kLacrimalRight: return 5;
    case kEyeBlendLeft: case kEyeBlendRight: return 6;
    case kEyeOcclusionLeft: case kEyeOcclusionRight: return 7;
    default: return 8;  // kEyelashesLeft, kEyelashesRight
  }
}

float srgb_to_linear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

std::vector<bool> kept_geometries(const ExportOptions& options) {
  std::vector<bool> keep(kGeometryCount, false);
  for (int g : options.parts.empty() ? default_export_parts() : options.parts) {
    if (g < 0 || g >= kGeometryCount)
      throw Error("export: part id " + std::to_string(g) + " is not a sub-geometry (0..16)");
    keep[g] = true;
  }
  return keep;
}

// Area-weighted vertex normals over the kept triangles, on model vertices: the vertices
// that a UV seam splits get the same normal, so seams do not show in the lighting.
std::vector<float> smooth_normals(const FaceModel& model, const std::vector<float>& x,
                                  const std::vector<int>& kept_triangles) {
  std::vector<double> acc(x.size(), 0.0);
  const auto& tri = model.triangles();
  for (int t : kept_triangles) {
    const int a = tri[3 * t], b = tri[3 * t + 1], c = tri[3 * t + 2];
    double e1[3], e2[3];
    for (int k = 0; k < 3; ++k) {
      e1[k] = double(x[3 * b + k]) - x[3 * a + k];
      e2[k] = double(x[3 * c + k]) - x[3 * a + k];
    }
    // |cross| is twice the area: summing unnormalised crosses weights by area.
    const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                         e1[0] * e2[1] - e1[1] * e2[0]};
    for (int v : {a, b, c})
      for (int k = 0; k < 3; ++k) acc[3 * v + k] += n[k];
  }
  std::vector<float> out(x.size(), 0.0f);
  for (size_t v = 0; v < x.size() / 3; ++v) {
    const double* n = &acc[3 * v];
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len > 0) {
      for (int k = 0; k < 3; ++k) out[3 * v + k] = float(n[k] / len);
    } else {
      out[3 * v + 2] = 1.0f;  // unused or degenerate vertex: any unit vector is valid
    }
  }
  return out;
}

std::vector<ExportMorphTarget> expression_targets(const FaceModel& model,
                                                  const std::vector<int>& to_vertex,
                                                  float zero_below_m) {
  std::vector<ExportMorphTarget> out(model.num_expressions());
  for (int j = 0; j < model.num_expressions(); ++j) {
    const std::vector<float> d = model.expression_shape(j);
    out[j].name = model.expression_names()[j];
    out[j].position_deltas.assign(to_vertex.size() * 3, 0.0f);
    float* dst = out[j].position_deltas.data();
    for (size_t k = 0; k < to_vertex.size(); ++k) {
      const float* s = &d[3 * size_t(to_vertex[k])];
      const float m = std::max({std::fabs(s[0]), std::fabs(s[1]), std::fabs(s[2])}) * kCmToM;
      if (m < zero_below_m) continue;
      for (int c = 0; c < 3; ++c) dst[3 * k + c] = s[c] * kCmToM;
    }
  }
  return out;
}

void check_finite(const std::vector<float>& a, const char* what) {
  for (size_t i = 0; i < a.size(); ++i)
    if (!std::isfinite(a[i]))
      throw Error(std::string("export: ") + what + " value " + std::to_string(i) +
                  " is not a finite number");
}

void check_texture(const ExportTexture& t, size_t index) {
  const auto& b = t.bytes;
  const bool jpeg = b.size() > 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF;
  const bool png = b.size() > 8 && b[0] == 0x89 && b[1] == 'P' && b[2] == 'N' && b[3] == 'G';
  if ((t.mime == "image/jpeg" && jpeg) || (t.mime == "image/png" && png)) return;
  throw Error("export: texture " + std::to_string(index) + " is not a " +
              (t.mime.empty() ? std::string("JPEG or PNG") : t.mime) +
              " image (mime must be image/jpeg or image/png and match the bytes)");
}

// The strand texture depends only on the model's UVs and the recipe: made once per
// process and recipe (~20 ms), not once per exported head.
const std::vector<uint8_t>& cached_eyelash_png(const FaceModel& model, const EyelashRecipe& r) {
  using Key = std::tuple<int, int, int, float, float, float, uint32_t, int, int, int>;
  static std::mutex mutex;
  static std::map<Key, std::vector<uint8_t>> cache;
  const Key key{model.num_triangles(), model.num_uvs(), r.size, r.spacing_px, r.root_width_px, r.min_length,
                r.seed, r.colour[0], r.colour[1], r.colour[2]};
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, eyelash_texture_png(model, r)).first;
  return it->second;
}

}  // namespace

std::vector<int> default_export_parts() {
  return {kFace,        kHeadNeck,      kMouthSocket,  kEyeSocketLeft,  kEyeSocketRight,
          kGumsTongue,  kTeeth,         kEyeballLeft,  kEyeballRight,   kEyelashesLeft,
          kEyelashesRight};
}

std::array<float, 2> gltf_uv(float u, float v) { return {u - std::floor(u), 1.0f - v}; }

ExportMesh build_export_mesh(const FaceModel& model, const std::vector<float>& vertices_cm,
                             const ExportOptions& options) {
  if (vertices_cm.size() != size_t(model.num_vertices()) * 3)
    throw Error("export: the shape has " + std::to_string(vertices_cm.size()) +
                " floats, the face model needs " + std::to_string(model.num_vertices() * 3));
  check_finite(vertices_cm, "vertex");
  if (!(options.morph_zero_below_m >= 0.0f))
    throw Error("export: morph_zero_below_m must be a non-negative number");
  const std::vector<bool> keep = kept_geometries(options);

  // Kept triangles and the group (primitive) that each used uv index belongs to.
  std::vector<int> kept, group_of_uv(model.num_uvs(), -1), tri_group;
  for (int t = 0; t < model.num_triangles(); ++t) {
    const int g = model.geometry_of_polygon(model.triangle_polygon()[t]);
    if (!keep[g]) continue;
    kept.push_back(t);
    tri_group.push_back(group_of_geometry(g));
    for (int c = 0; c < 3; ++c) group_of_uv[model.triangle_uv()[3 * t + c]] = tri_group.back();
  }

  ExportMesh m;
  std::vector<int> export_of_uv(model.num_uvs(), -1);
  for (int gr = 0; gr < kNumGroups; ++gr)
    for (int uv = 0; uv < model.num_uvs(); ++uv)
      if (group_of_uv[uv] == gr) {
        export_of_uv[uv] = static_cast<int>(m.export_to_model_uv.size());
        m.export_to_model_uv.push_back(uv);
        m.export_to_model_vertex.push_back(model.uv_vertex()[uv]);
      }

  const std::vector<float> normals = smooth_normals(model, vertices_cm, kept);
  for (size_t k = 0; k < m.export_to_model_uv.size(); ++k) {
    const int uv = m.export_to_model_uv[k], v = m.export_to_model_vertex[k];
    for (int c = 0; c < 3; ++c) {
      m.positions.push_back(vertices_cm[3 * v + c] * kCmToM);
      m.normals.push_back(normals[3 * v + c]);
    }
    const auto st = gltf_uv(model.uv()[2 * uv], model.uv()[2 * uv + 1]);
    m.uvs.insert(m.uvs.end(), st.begin(), st.end());
  }

  std::vector<int> primitive_of_group(kNumGroups, -1);
  for (size_t i = 0; i < kept.size(); ++i) {
    int& p = primitive_of_group[tri_group[i]];
    if (p < 0) {
      // Groups first appear in geometry order, so primitives come out in group order.
      const MaterialGroup& g = kGroups[tri_group[i]];
      ExportPrimitive prim;
      prim.material = g.name;
      for (int c = 0; c < 3; ++c) prim.base_color[c] = srgb_to_linear(g.srgb[c]);
      prim.base_color[3] = g.alpha;
      prim.roughness = g.roughness;
      prim.double_sided = g.double_sided;
      p = static_cast<int>(m.primitives.size());
      m.primitives.push_back(std::move(prim));
    }
    for (int c = 0; c < 3; ++c)
      m.primitives[p].indices.push_back(
          uint32_t(export_of_uv[model.triangle_uv()[3 * kept[i] + c]]));
  }

  if (options.include_morph_targets)
    m.morph_targets = expression_targets(model, m.export_to_model_vertex,
                                         options.morph_zero_below_m);
  for (int v : model.landmark_vertices())
    m.landmarks68.push_back({vertices_cm[3 * v] * kCmToM, vertices_cm[3 * v + 1] * kCmToM,
                             vertices_cm[3 * v + 2] * kCmToM});
  return m;
}

int attach_texture(ExportMesh& mesh, const std::string& material, ExportTexture texture) {
  check_texture(texture, mesh.textures.size());
  const int index = static_cast<int>(mesh.textures.size());
  bool found = false;
  for (auto& p : mesh.primitives) {
    if (p.material != material) continue;
    p.texture = index;
    std::fill(p.base_color, p.base_color + 3, 1.0f);  // the texture carries the colour
    found = true;
  }
  if (!found) throw Error("export: no primitive has the material '" + material + "'");
  mesh.textures.push_back(std::move(texture));
  return index;
}

int attach_eyelash_strands(ExportMesh& mesh, const FaceModel& model, const EyelashRecipe& recipe) {
  auto it = std::find_if(mesh.primitives.begin(), mesh.primitives.end(),
                         [](const ExportPrimitive& p) { return p.material == "eyelashes"; });
  if (it == mesh.primitives.end()) return -1;
  it->alpha_mode = AlphaMode::kMask;
  it->alpha_cutoff = 0.5f;
  return attach_texture(mesh, "eyelashes", {"image/png", cached_eyelash_png(model, recipe)});
}

void check_export_mesh(const ExportMesh& mesh) {
  const size_t n = mesh.positions.size() / 3;
  if (n == 0 || mesh.positions.size() % 3 != 0)
    throw Error("export: the mesh has no vertices or a partial one");
  if (mesh.normals.size() != 3 * n || mesh.uvs.size() != 2 * n)
    throw Error("export: normals or uvs do not match the number of vertices");
  if (!mesh.export_to_model_vertex.empty() && mesh.export_to_model_vertex.size() != n)
    throw Error("export: export_to_model_vertex does not match the number of vertices");
  check_finite(mesh.positions, "position");
  check_finite(mesh.normals, "normal");
  check_finite(mesh.uvs, "uv");
  if (mesh.primitives.empty()) throw Error("export: the mesh has no primitives");
  for (const auto& p : mesh.primitives) {
    if (p.material.empty()) throw Error("export: a primitive has no material name");
    if (p.indices.empty() || p.indices.size() % 3 != 0)
      throw Error("export: primitive '" + p.material + "' has no or partial triangles");
    if (*std::max_element(p.indices.begin(), p.indices.end()) >= n)
      throw Error("export: primitive '" + p.material + "' indexes a missing vertex");
    if (p.texture < -1 || p.texture >= static_cast<int>(mesh.textures.size()))
      throw Error("export: primitive '" + p.material + "' uses a missing texture");
    if (p.alpha_mode == AlphaMode::kMask && !(p.alpha_cutoff >= 0.0f && p.alpha_cutoff <= 1.0f))
      throw Error("export: primitive '" + p.material + "' has an alpha cutoff outside 0..1");
  }
  for (const auto& t : mesh.morph_targets) {
    if (t.name.empty()) throw Error("export: a morph target has no name");
    if (t.position_deltas.size() != 3 * n)
      throw Error("export: morph target '" + t.name + "' does not match the vertices");
    check_finite(t.position_deltas, "morph target delta");
  }
  for (size_t i = 0; i < mesh.textures.size(); ++i) check_texture(mesh.textures[i], i);
  for (const auto& l : mesh.landmarks68)
    for (float f : l)
      if (!std::isfinite(f)) throw Error("export: a landmark is not a finite point");
}

}  // namespace headcast
