#include "core/model/face_model.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "core/common/binary_io.h"
#include "core/common/error.h"
#include "core/common/paths.h"

namespace headcast {
namespace {

// Non-comment, non-empty lines of a text file.
std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot open face model file '" + path + "'");
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    lines.push_back(line);
  }
  return lines;
}

std::vector<GeometryRange> read_geometries(const std::string& path) {
  std::vector<GeometryRange> out;
  for (const auto& line : read_lines(path)) {
    std::istringstream s(line);
    std::string group;
    int ordinal = 0, v_count = 0, p_count = 0;
    GeometryRange g;
    s >> group >> ordinal >> g.key >> g.v_first >> g.v_last >> v_count >> g.p_first >> g.p_last >>
        p_count >> g.uv_first >> g.uv_last >> g.material;
    if (!s) throw Error("malformed line in '" + path + "': " + line);
    if (group != "geometry") continue;
    if (ordinal != static_cast<int>(out.size()))
      throw Error("'" + path + "': geometries out of order at " + g.key);
    out.push_back(g);
  }
  if (out.size() != kGeometryCount)
    throw Error("'" + path + "' lists " + std::to_string(out.size()) + " geometries, expected 17");
  return out;
}

void dequantise_add(const int16_t* q, float scale, float c, size_t n, float* x) {
  const float f = c * scale;
  for (size_t i = 0; i < n; ++i) x[i] += f * static_cast<float>(q[i]);
}

}  // namespace

FaceModel FaceModel::load_default() { return load(data_path("ict")); }

FaceModel FaceModel::load(const std::string& dir) {
  FaceModel m;
  const auto p = [&](const char* name) { return dir + "/" + name; };
  m.neutral_ = read_raw_array<float>(p("neutral.f32"));
  if (m.neutral_.empty() || m.neutral_.size() % 3 != 0)
    throw Error("'" + p("neutral.f32") + "' is not a V x 3 float array");
  m.num_vertices_ = static_cast<int>(m.neutral_.size() / 3);
  const size_t n3 = m.neutral_.size();

  m.identity_scale_ = read_raw_array<float>(p("identity_scale.f32"));
  m.num_identity_ = static_cast<int>(m.identity_scale_.size());
  m.identity_q_ = read_raw_array<int16_t>(p("identity.i16"), static_cast<long>(n3 * m.num_identity_));
  m.expression_scale_ = read_raw_array<float>(p("expression_scale.f32"));
  m.num_expressions_ = static_cast<int>(m.expression_scale_.size());
  m.expression_q_ =
      read_raw_array<int16_t>(p("expression.i16"), static_cast<long>(n3 * m.num_expressions_));
  m.expression_names_ = read_lines(p("expression_names.txt"));
  if (static_cast<int>(m.expression_names_.size()) != m.num_expressions_)
    throw Error("expression_names.txt lists " + std::to_string(m.expression_names_.size()) +
                " names for " + std::to_string(m.num_expressions_) + " expression shapes");

  m.poly_offsets_ = read_raw_array<int32_t>(p("poly_offsets.i32"));
  m.poly_vertex_ = read_raw_array<int32_t>(p("poly_vertex.i32"));
  m.poly_uv_ = read_raw_array<int32_t>(p("poly_uv.i32"), static_cast<long>(m.poly_vertex_.size()));
  if (m.poly_offsets_.empty() ||
      m.poly_offsets_.back() != static_cast<int32_t>(m.poly_vertex_.size()))
    throw Error("poly_offsets.i32 does not end at the corner count of poly_vertex.i32");
  m.triangles_ = read_raw_array<int32_t>(p("triangles.i32"));
  m.triangle_uv_ = read_raw_array<int32_t>(p("triangle_uv.i32"), static_cast<long>(m.triangles_.size()));
  m.triangle_polygon_ =
      read_raw_array<int32_t>(p("triangle_polygon.i32"), static_cast<long>(m.triangles_.size() / 3));
  m.uv_ = read_raw_array<float>(p("uv.f32"));
  m.uv_vertex_ = read_raw_array<int32_t>(p("uv_vertex.i32"), static_cast<long>(m.uv_.size() / 2));
  m.symmetry_ = read_raw_array<int32_t>(p("symmetry.i32"), m.num_vertices_);

  const int V = m.num_vertices_;
  const int UV = m.num_uvs();
  for (int32_t v : m.triangles_)
    if (v < 0 || v >= V) throw Error("triangles.i32 has vertex index " + std::to_string(v) + " out of range");
  for (int32_t t : m.triangle_uv_)
    if (t < 0 || t >= UV) throw Error("triangle_uv.i32 has uv index " + std::to_string(t) + " out of range");
  for (int32_t v : m.uv_vertex_)
    if (v < 0 || v >= V) throw Error("uv_vertex.i32 has vertex index out of range");

  m.geometries_ = read_geometries(p("geometry_ranges.txt"));
  if (m.geometries_.back().v_last != V - 1)
    throw Error("geometry_ranges.txt does not cover the " + std::to_string(V) + " vertices");

  const auto lm_lines = read_lines(p("landmarks68.txt"));
  if (lm_lines.size() != kNumLandmarks)
    throw Error("landmarks68.txt has " + std::to_string(lm_lines.size()) + " rows, expected 68");
  for (const auto& line : lm_lines) {
    std::istringstream s(line);
    int id = 0, vertex = 0;
    s >> id >> vertex;
    if (!s || id < 1 || id > kNumLandmarks || vertex < 0 || vertex >= V)
      throw Error("malformed row in landmarks68.txt: " + line);
    m.landmarks_[id - 1] = vertex;
  }
  m.jaw_sub_ = m.landmarks_;
  for (const auto& line : read_lines(p("jawline_substitutes.txt"))) {
    std::istringstream s(line);
    std::string side;
    int id = 0, vertex = 0, default_vertex = 0;
    s >> side >> id >> vertex >> default_vertex;
    if (!s || id < 1 || id > kNumLandmarks || vertex < 0 || vertex >= V)
      throw Error("malformed row in jawline_substitutes.txt: " + line);
    m.jaw_sub_[id - 1] = vertex;
  }
  return m;
}

void FaceModel::add_identity(const std::vector<float>& coeffs, std::vector<float>& x) const {
  const size_t n3 = neutral_.size();
  const int k_max = std::min<int>(static_cast<int>(coeffs.size()), num_identity_);
  for (int k = 0; k < k_max; ++k) {
    if (coeffs[k] == 0.f) continue;
    dequantise_add(identity_q_.data() + k * n3, identity_scale_[k], coeffs[k], n3, x.data());
  }
}

void FaceModel::add_expression(const std::vector<float>& weights, std::vector<float>& x) const {
  const size_t n3 = neutral_.size();
  const int j_max = std::min<int>(static_cast<int>(weights.size()), num_expressions_);
  for (int j = 0; j < j_max; ++j) {
    if (weights[j] == 0.f) continue;
    dequantise_add(expression_q_.data() + j * n3, expression_scale_[j], weights[j], n3, x.data());
  }
}

std::vector<float> FaceModel::shape(const std::vector<float>& identity_coeffs,
                                    const std::vector<float>& expression_weights) const {
  std::vector<float> x = neutral_;
  add_identity(identity_coeffs, x);
  add_expression(expression_weights, x);
  return x;
}

std::vector<float> FaceModel::identity_mode(int k) const {
  std::vector<float> d(neutral_.size(), 0.f);
  dequantise_add(identity_q_.data() + k * neutral_.size(), identity_scale_.at(k), 1.f, d.size(), d.data());
  return d;
}

std::vector<float> FaceModel::expression_shape(int j) const {
  std::vector<float> d(neutral_.size(), 0.f);
  dequantise_add(expression_q_.data() + j * neutral_.size(), expression_scale_.at(j), 1.f, d.size(),
                 d.data());
  return d;
}

int FaceModel::geometry_of_polygon(int p) const {
  for (int g = 0; g < static_cast<int>(geometries_.size()); ++g)
    if (p >= geometries_[g].p_first && p <= geometries_[g].p_last) return g;
  return -1;
}

int FaceModel::geometry_of_vertex(int v) const {
  for (int g = 0; g < static_cast<int>(geometries_.size()); ++g)
    if (geometries_[g].contains_vertex(v)) return g;
  return -1;
}

}  // namespace headcast
