#include "service/wire/avatar_messages.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/common/error.h"
#include "service/wire/rig_messages.h"

namespace headcast::wire {

void fill_topology(const AvatarTopology& t, v1::Topology* out) {
  out->set_num_positions(static_cast<uint32_t>(t.num_positions()));
  out->mutable_position_index()->Add(t.position_index.begin(), t.position_index.end());
  out->mutable_uvs()->Add(t.uvs.begin(), t.uvs.end());
  for (const AvatarPrimitive& p : t.primitives) {
    v1::SubMesh* s = out->add_sub_meshes();
    s->set_material(p.material);
    s->mutable_indices()->Add(p.indices.begin(), p.indices.end());
    s->set_textured(p.textured);
    s->set_double_sided(p.double_sided);
    s->mutable_base_color()->Add(p.base_color.begin(), p.base_color.end());
  }
  for (const std::string& n : t.morph_target_names) out->add_morph_target_names(n);
  out->mutable_landmark_positions()->Add(t.landmark_positions.begin(), t.landmark_positions.end());
  out->mutable_base_positions()->Add(t.base_positions_m.begin(), t.base_positions_m.end());
  if (!t.rig.empty()) fill_expression_basis(t.rig, out->mutable_expression_basis());
}

AvatarTopology topology_from_proto(const v1::Topology& m) {
  AvatarTopology t;
  const uint32_t np = m.num_positions();
  t.position_index.assign(m.position_index().begin(), m.position_index().end());
  for (uint32_t p : t.position_index)
    if (p >= np) throw Error("topology: an export vertex points past the positions");
  t.position_vertex.resize(np, -1);  // model vertex ids are not sent; unknown here
  t.uvs.assign(m.uvs().begin(), m.uvs().end());
  if (t.uvs.size() != 2 * t.position_index.size()) throw Error("topology: UVs do not match the export vertices");
  for (const v1::SubMesh& s : m.sub_meshes()) {
    AvatarPrimitive p;
    p.material = s.material();
    p.indices.assign(s.indices().begin(), s.indices().end());
    for (uint32_t i : p.indices)
      if (i >= t.position_index.size()) throw Error("topology: sub-mesh '" + p.material + "' indexes a missing vertex");
    p.textured = s.textured();
    p.double_sided = s.double_sided();
    for (int i = 0; i < 4 && i < s.base_color_size(); ++i) p.base_color[i] = s.base_color(i);
    t.primitives.push_back(std::move(p));
  }
  t.morph_target_names.assign(m.morph_target_names().begin(), m.morph_target_names().end());
  t.landmark_positions.assign(m.landmark_positions().begin(), m.landmark_positions().end());
  for (uint32_t p : t.landmark_positions)
    if (p >= np) throw Error("topology: a landmark points past the positions");
  t.base_positions_m.assign(m.base_positions().begin(), m.base_positions().end());
  if (!t.base_positions_m.empty() && t.base_positions_m.size() != 3 * size_t{np})
    throw Error("topology: base positions do not match num_positions");
  t.rig = expression_rig_from_proto(m);
  return t;
}

void fill_mesh(const EncodedPositions& e, uint64_t version, int64_t ready_unix_us, v1::MeshUpdate* out) {
  out->set_version(version);
  out->set_encoding(static_cast<v1::PositionEncoding>(e.encoding));
  out->set_positions(e.bytes);
  if (e.encoding != Encoding::kFloat32) {
    out->mutable_scale()->Add(e.scale.begin(), e.scale.end());
    out->mutable_offset()->Add(e.offset.begin(), e.offset.end());
  }
  out->set_deflated(e.deflated);
  out->set_ready_unix_us(ready_unix_us);
}

EncodedPositions positions_from_proto(const v1::MeshUpdate& m) {
  EncodedPositions e;
  e.encoding = static_cast<Encoding>(m.encoding());
  e.bytes = m.positions();
  if (e.encoding != Encoding::kFloat32) {
    if (m.scale_size() != 3 || m.offset_size() != 3) throw Error("mesh update: scale and offset need 3 values each");
    for (int a = 0; a < 3; ++a) e.scale[a] = m.scale(a), e.offset[a] = m.offset(a);
  }
  e.deflated = m.deflated();
  return e;
}

ExportMesh export_mesh_from_wire(const AvatarTopology& t, const std::vector<float>& positions_m,
                                 const AvatarTextures& textures) {
  return export_mesh_from_wire(t, positions_m, textures, rig_morph_targets(t));
}

ExportMesh export_mesh_from_wire(const AvatarTopology& t, const std::vector<float>& positions_m,
                                 const AvatarTextures& textures, const std::vector<ExportMorphTarget>& morph_targets) {
  const size_t np = positions_m.size() / 3;
  // Area-weighted smooth normals per position, so seams (split export vertices) stay smooth.
  std::vector<Eigen::Vector3f> n(np, Eigen::Vector3f::Zero());
  auto pos = [&](uint32_t ev) { return Eigen::Vector3f::Map(&positions_m[3 * size_t{t.position_index[ev]}]); };
  for (const AvatarPrimitive& p : t.primitives)
    for (size_t i = 0; i + 2 < p.indices.size(); i += 3) {
      const Eigen::Vector3f c = (pos(p.indices[i + 1]) - pos(p.indices[i])).cross(pos(p.indices[i + 2]) - pos(p.indices[i]));
      for (int k = 0; k < 3; ++k) n[t.position_index[p.indices[i + k]]] += c;
    }
  ExportMesh m;
  m.positions = t.expand(positions_m);
  m.normals.resize(m.positions.size());
  for (size_t v = 0; v < t.position_index.size(); ++v) {
    Eigen::Vector3f nv = n[t.position_index[v]];
    nv = nv.norm() > 0 ? nv.normalized() : Eigen::Vector3f(0, 0, 1);
    for (int a = 0; a < 3; ++a) m.normals[3 * v + a] = nv[a];
  }
  m.uvs = t.uvs;
  for (const AvatarPrimitive& p : t.primitives) {
    ExportPrimitive e;
    e.material = p.material;
    e.indices = p.indices;
    for (int i = 0; i < 4; ++i) e.base_color[i] = p.base_color[i];
    e.double_sided = p.double_sided;
    m.primitives.push_back(std::move(e));
  }
  for (uint32_t l : t.landmark_positions)
    m.landmarks68.push_back({positions_m[3 * l], positions_m[3 * l + 1], positions_m[3 * l + 2]});
  m.morph_targets = morph_targets;  // none from a daemon that sends no expression basis
  for (const MaterialTexture& tex : textures) attach_texture(m, tex.material, tex.texture);
  return m;
}

}  // namespace headcast::wire
