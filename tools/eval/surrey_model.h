#pragma once
// The Surrey Face Model (SFM, public shape-only, 3448 vertices) from the test fixture in
// tests/data/sfm (see its README.md). NON-COMMERCIAL: evaluation only, never product data.
//
// Its own frame: millimetres, +x the subject's left, +y up, +z out of the face, triangles
// counter-clockwise seen from outside, UVs with v pointing DOWN (eos). These are the
// ICT model's axes (core/model/face_model.h), so surrey_to_model_cm() only changes the
// unit, and the renderer, HeadRotation and PnP conventions of core/render/camera.h hold
// for an SFM head exactly as for an ICT head (checked by tests/tools/eval/surrey_model_test.cpp).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace headcast::eval {

// How an iBUG-68 point sits on the SFM (ibug68_to_vertex.txt).
enum class SurreyLandmark {
  kFixed,         // a fixed vertex
  kContourRight,  // jaw outline 1-8 (subject's right): no fixed vertex
  kContourLeft,   // jaw outline 10-17: no fixed vertex
  kUndefined,     // inner mouth corners 61 and 65: not in the model
};

class SurreyModel {
 public:
  static constexpr int kNumVertices = 3448, kNumComponents = 63, kNumTriangles = 6736;

  // Loads mean.f32, basis.f32, eigenvalues.f32, triangles.i32, uv.f32 and
  // ibug68_to_vertex.txt from `dir`; throws headcast::Error naming a missing or malformed file.
  static SurreyModel load(const std::string& dir);
  // The committed fixture: fixture_path("sfm").
  static SurreyModel load_fixture();

  const std::vector<float>& mean_mm() const { return mean_; }             // V*3
  const std::vector<float>& eigenvalues() const { return eigenvalues_; }  // mm^2, descending
  // mean + basis * (alpha .* sqrt(eigenvalues)), V*3 floats in mm. alpha holds up to 63
  // coefficients in standard deviations (missing ones are 0); throws Error for more.
  std::vector<float> sample_mm(const std::vector<float>& alpha) const;

  const std::vector<int32_t>& triangles() const { return triangles_; }  // T*3, CCW
  const std::vector<float>& uv_eos() const { return uv_; }              // V*2, v down
  // (u, 1 - v) per vertex: the renderer's OBJ convention (MeshView::uv, v up).
  std::vector<float> uv_obj() const;

  // Vertex of iBUG landmark i (0-based: landmark i+1), -1 where there is no fixed vertex.
  const std::array<int, 68>& landmark_vertices() const { return landmark_vertex_; }
  const std::array<SurreyLandmark, 68>& landmark_kinds() const { return landmark_kind_; }
  bool landmark_defined(int i) const { return landmark_vertex_[i] >= 0; }

 private:
  std::vector<float> mean_, basis_, eigenvalues_, uv_;
  std::vector<int32_t> triangles_;
  std::array<int, 68> landmark_vertex_{};
  std::array<SurreyLandmark, 68> landmark_kind_{};
};

// 63 coefficients, N(0, 1) truncated to +-truncate_sd (by rejection), from
// EvalRandom(seed) (tools/eval/eval_random.h): the same on every platform.
std::vector<float> sample_surrey_coefficients(uint64_t seed, double truncate_sd = 3.0);

// SFM millimetres -> the model frame the renderer uses (centimetres, the same axes).
std::vector<float> surrey_to_model_cm(const std::vector<float>& vertices_mm);

}  // namespace headcast::eval
