#pragma once
// The ICT Face Model (Light) as headcast ships it in data/ict: neutral head, 100 identity
// modes, 53 ARKit-named expression shapes, topology (quads + triangles, fan-triangulated),
// UVs with seams, 17 sub-geometries, the 68 iBUG landmark vertices and the jaw-line
// substitutes. Units are centimetres; axes: +x subject's left, +y up, +z out of the face.
//
// Identity and expression deltas are stored as int16 with one scale per mode (see
// data/ict/HEADCAST.md for the measured loss); they are dequantised on use.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace headcast {

struct GeometryRange {
  std::string key;       // e.g. "face", "head_neck", "teeth"
  int v_first = 0, v_last = -1;   // owned vertex range, inclusive
  int p_first = 0, p_last = -1;   // polygon range, inclusive
  int uv_first = 0, uv_last = -1; // uv range, inclusive
  std::string material;  // usemtl name(s), '+'-joined
  bool contains_vertex(int v) const { return v >= v_first && v <= v_last; }
};

// Indices of the sub-geometries in FaceModel::geometries().
enum GeometryId : int {
  kFace = 0, kHeadNeck = 1, kMouthSocket = 2, kEyeSocketLeft = 3, kEyeSocketRight = 4,
  kGumsTongue = 5, kTeeth = 6, kEyeballLeft = 7, kEyeballRight = 8,
  kLacrimalLeft = 9, kLacrimalRight = 10, kEyeBlendLeft = 11, kEyeBlendRight = 12,
  kEyeOcclusionLeft = 13, kEyeOcclusionRight = 14, kEyelashesLeft = 15, kEyelashesRight = 16,
  kGeometryCount = 17
};

constexpr int kNumLandmarks = 68;

class FaceModel {
 public:
  // Loads data/ict-style directory; throws headcast::Error naming any missing or
  // inconsistent file.
  static FaceModel load(const std::string& dir);
  // Loads from the default data directory (data_path("ict")).
  static FaceModel load_default();

  int num_vertices() const { return num_vertices_; }
  int num_identity_modes() const { return num_identity_; }
  int num_expressions() const { return num_expressions_; }
  int num_triangles() const { return static_cast<int>(triangles_.size() / 3); }
  int num_polygons() const { return static_cast<int>(poly_offsets_.size()) - 1; }
  int num_uvs() const { return static_cast<int>(uv_.size() / 2); }

  // Neutral vertex positions, V*3 floats (cm).
  const std::vector<float>& neutral() const { return neutral_; }

  // x += sum_k coeffs[k] * identity_k for k < coeffs.size() (coefficients in standard
  // deviations). x has V*3 floats.
  void add_identity(const std::vector<float>& coeffs, std::vector<float>& x) const;
  // x += weights[j] * expression_j (weights 0..1, zeros skipped).
  void add_expression(const std::vector<float>& weights, std::vector<float>& x) const;
  // neutral + identity(coeffs) + expression(weights).
  std::vector<float> shape(const std::vector<float>& identity_coeffs,
                           const std::vector<float>& expression_weights = {}) const;
  // Dequantised delta of identity mode k (V*3 floats, +1 sd) or expression j (weight 1).
  std::vector<float> identity_mode(int k) const;
  std::vector<float> expression_shape(int j) const;

  const std::vector<std::string>& expression_names() const { return expression_names_; }

  // Polygons: corners poly_offsets[p] .. poly_offsets[p+1]-1 in poly_vertex / poly_uv.
  const std::vector<int32_t>& poly_offsets() const { return poly_offsets_; }
  const std::vector<int32_t>& poly_vertex() const { return poly_vertex_; }
  const std::vector<int32_t>& poly_uv() const { return poly_uv_; }
  // Fan triangulation: T*3 vertex indices, T*3 uv indices, source polygon of each triangle.
  const std::vector<int32_t>& triangles() const { return triangles_; }
  const std::vector<int32_t>& triangle_uv() const { return triangle_uv_; }
  const std::vector<int32_t>& triangle_polygon() const { return triangle_polygon_; }
  // UVs (u, v) per uv index, OBJ convention: v up, tile = floor(u).
  const std::vector<float>& uv() const { return uv_; }
  // The vertex each uv index belongs to.
  const std::vector<int32_t>& uv_vertex() const { return uv_vertex_; }
  // Mirror vertex (x -> -x) of each vertex in the neutral, or -1.
  const std::vector<int32_t>& symmetry() const { return symmetry_; }

  const std::vector<GeometryRange>& geometries() const { return geometries_; }
  // The sub-geometry of polygon p (binary search over polygon ranges).
  int geometry_of_polygon(int p) const;
  int geometry_of_vertex(int v) const;

  // Vertex of iBUG landmark i (0-based: landmark number i+1).
  const std::array<int, kNumLandmarks>& landmark_vertices() const { return landmarks_; }
  // Jaw-line substitutes for landmarks 1-8 and 10-17 (further back on the jaw, better
  // for turned views): substitute_of[i] == landmark_vertices[i] where there is none.
  const std::array<int, kNumLandmarks>& landmark_jaw_substitutes() const { return jaw_sub_; }

 private:
  int num_vertices_ = 0, num_identity_ = 0, num_expressions_ = 0;
  std::vector<float> neutral_;
  std::vector<int16_t> identity_q_, expression_q_;
  std::vector<float> identity_scale_, expression_scale_;
  std::vector<std::string> expression_names_;
  std::vector<int32_t> poly_offsets_, poly_vertex_, poly_uv_;
  std::vector<int32_t> triangles_, triangle_uv_, triangle_polygon_;
  std::vector<float> uv_;
  std::vector<int32_t> uv_vertex_, symmetry_;
  std::vector<GeometryRange> geometries_;
  std::array<int, kNumLandmarks> landmarks_{};
  std::array<int, kNumLandmarks> jaw_sub_{};
};

}  // namespace headcast
