#include "core/io/obj_writer.h"

#include <charconv>
#include <filesystem>
#include <unordered_map>

#include "core/common/binary_io.h"
#include "core/common/error.h"

namespace headcast {
namespace {

namespace fs = std::filesystem;

// Text builder with std::to_chars: shortest round-trip floats (exact values, short lines)
// that never depend on the process locale (a "de_DE" iostream would write "0,5").
class Text {
 public:
  Text& operator<<(const std::string& s) { out_ += s; return *this; }
  Text& operator<<(const char* s) { out_ += s; return *this; }
  Text& operator<<(char c) { out_ += c; return *this; }
  Text& operator<<(float f) { return put(f); }
  Text& operator<<(size_t n) { return put(n); }
  const std::string& str() const { return out_; }

 private:
  template <typename T>
  Text& put(T v) {
    char buf[32];
    out_.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
    return *this;
  }
  std::string out_;
};

void write_text(const fs::path& path, const std::string& text) {
  write_file_atomic(path.string(), text.data(), text.size());
}

std::string material_library(const ExportMesh& mesh, const std::string& obj_path) {
  Text t;
  t << "# headcast head materials; Kd is the linear base colour (as glTF's baseColorFactor)\n";
  for (const auto& p : mesh.primitives) {
    const float* c = p.base_color;
    t << "\nnewmtl " << p.material << '\n'
      << "Kd " << c[0] << ' ' << c[1] << ' ' << c[2] << '\n'
      << "Ks 0 0 0\n"
      << "d " << c[3] << '\n'
      << "Pr " << p.roughness << "\nPm 0\nillum 1\n";  // PBR roughness/metallic (Blender)
    if (p.texture >= 0)
      t << "map_Kd " << obj_texture_file_name(obj_path, mesh, p.texture) << '\n';
    // A cut-out (the eyelash strands): the same PNG's alpha is the dissolve map.
    if (p.texture >= 0 && p.alpha_mode == AlphaMode::kMask)
      t << "map_d " << obj_texture_file_name(obj_path, mesh, p.texture) << '\n';
  }
  return t.str();
}

}  // namespace

std::string obj_texture_file_name(const std::string& obj_path, const ExportMesh& mesh, int i) {
  const char* ext = mesh.textures.at(i).mime == "image/png" ? ".png" : ".jpg";
  return fs::path(obj_path).stem().string() + "_tex" + std::to_string(i) + ext;
}

void write_obj(const std::string& obj_path, const ExportMesh& mesh) {
  check_export_mesh(mesh);
  const fs::path obj(obj_path);
  if (obj.filename().empty() || obj.stem().empty())
    throw Error("export: '" + obj_path + "' is not a file name for the OBJ");
  const fs::path dir = obj.parent_path();
  const std::string stem = obj.stem().string();

  for (size_t i = 0; i < mesh.textures.size(); ++i) {
    const auto& bytes = mesh.textures[i].bytes;
    const fs::path file = dir / obj_texture_file_name(obj_path, mesh, int(i));
    write_file_atomic(file.string(), bytes.data(), bytes.size());
  }
  write_text(dir / (stem + ".mtl"), material_library(mesh, obj_path));

  // Weld: one `v` per model vertex (first export vertex that maps to it); vt and vn stay
  // per export vertex, so seams keep their own UVs. Without a model map, no welding.
  const size_t n = mesh.positions.size() / 3;
  const bool has_map = mesh.export_to_model_vertex.size() == n;
  std::vector<size_t> v_of(n);
  std::vector<size_t> v_source;
  std::unordered_map<int, size_t> welded;
  for (size_t k = 0; k < n; ++k) {
    const int key = has_map ? mesh.export_to_model_vertex[k] : int(k);
    const auto [it, fresh] = welded.emplace(key, v_source.size());
    if (fresh) v_source.push_back(k);
    v_of[k] = it->second;
  }

  Text t;
  t << "# headcast head export\n"
    << "# units: metres; axes: +x subject's left, +y up, +z forward (same as the GLB)\n"
    << "# " << v_source.size() << " positions, " << n << " texture coordinates and normals\n"
    << "mtllib " << stem << ".mtl\n";
  const auto& p = mesh.positions;
  for (size_t k : v_source)
    t << "v " << p[3 * k] << ' ' << p[3 * k + 1] << ' ' << p[3 * k + 2] << '\n';
  for (size_t k = 0; k < n; ++k)  // back to OBJ's v-up convention
    t << "vt " << mesh.uvs[2 * k] << ' ' << 1.0f - mesh.uvs[2 * k + 1] << '\n';
  const auto& nr = mesh.normals;
  for (size_t k = 0; k < n; ++k)
    t << "vn " << nr[3 * k] << ' ' << nr[3 * k + 1] << ' ' << nr[3 * k + 2] << '\n';
  for (const auto& prim : mesh.primitives) {
    t << "usemtl " << prim.material << '\n';
    for (size_t i = 0; i < prim.indices.size(); i += 3) {
      t << 'f';
      for (size_t c = 0; c < 3; ++c) {
        const size_t k = prim.indices[i + c];  // OBJ indices are 1-based
        t << ' ' << v_of[k] + 1 << '/' << k + 1 << '/' << k + 1;
      }
      t << '\n';
    }
  }
  write_text(obj, t.str());
}

}  // namespace headcast
