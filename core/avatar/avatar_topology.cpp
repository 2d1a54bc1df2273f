#include "core/avatar/avatar_topology.h"

#include <unordered_map>

#include "core/common/error.h"
#include "core/io/material_names.h"
#include "core/io/mesh_export.h"
#include "core/model/face_model.h"

namespace headcast {

AvatarTopology AvatarTopology::build(const FaceModel& model) {
  // Built from the export mesh itself, so it cannot drift from what the GLB holds.
  ExportOptions o;
  o.include_morph_targets = false;
  const ExportMesh mesh = build_export_mesh(model, model.neutral(), o);
  AvatarTopology t;
  std::unordered_map<int, uint32_t> position_of;
  t.position_index.reserve(mesh.export_to_model_vertex.size());
  for (int v : mesh.export_to_model_vertex) {
    auto [it, added] = position_of.emplace(v, static_cast<uint32_t>(t.position_vertex.size()));
    if (added) t.position_vertex.push_back(v);
    t.position_index.push_back(it->second);
  }
  t.uvs = mesh.uvs;
  for (const ExportPrimitive& p : mesh.primitives) {
    AvatarPrimitive a;
    a.material = p.material;
    a.indices = p.indices;
    a.textured = p.material == kSkinMaterial;  // what attach_texture targets (avatar_glb.cpp)
    for (int i = 0; i < 4; ++i) a.base_color[i] = p.base_color[i];
    a.double_sided = p.double_sided;
    t.primitives.push_back(std::move(a));
  }
  t.morph_target_names = model.expression_names();
  for (int v : model.landmark_vertices()) {
    auto it = position_of.find(v);
    if (it == position_of.end()) throw Error("avatar topology: landmark vertex " + std::to_string(v) + " is not exported");
    t.landmark_positions.push_back(it->second);
  }
  t.base_positions_m = t.positions_m(model.neutral());
  t.rig = build_expression_rig(model, t);
  return t;
}

std::vector<float> AvatarTopology::positions_m(const std::vector<float>& vertices_cm) const {
  std::vector<float> out(position_vertex.size() * 3);
  for (size_t i = 0; i < position_vertex.size(); ++i)
    for (int a = 0; a < 3; ++a) out[3 * i + a] = 0.01f * vertices_cm[3 * static_cast<size_t>(position_vertex[i]) + a];
  return out;
}

std::vector<float> AvatarTopology::expand(const std::vector<float>& positions) const {
  std::vector<float> out(position_index.size() * 3);
  for (size_t i = 0; i < position_index.size(); ++i)
    for (int a = 0; a < 3; ++a) out[3 * i + a] = positions[3 * static_cast<size_t>(position_index[i]) + a];
  return out;
}

}  // namespace headcast
