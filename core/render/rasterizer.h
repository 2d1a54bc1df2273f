#pragma once
// A small software rasteriser: perspective camera, z-buffer, per-pixel interpolated
// normals, Lambert shading from directional lights plus ambient, optional texture.
// It renders the database heads (paper section 2.1.1), synthetic test subjects and
// visibility buffers for texturing. Single-threaded and deterministic.
#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "core/render/camera.h"

namespace headcast {

// A triangle mesh seen through raw arrays (no copies): vertices V*3 floats (cm),
// triangles T*3 vertex indices; optional per-corner UVs (uv: UV*2 floats, OBJ
// convention, triangle_uv: T*3 uv indices).
struct MeshView {
  const float* vertices = nullptr;
  int num_vertices = 0;
  const int32_t* triangles = nullptr;
  int num_triangles = 0;
  const float* uv = nullptr;
  const int32_t* triangle_uv = nullptr;
};

// Direction towards the light in CAMERA coordinates (x right, y down, z forward), so the
// lights stay fixed with respect to the camera when the head turns.
struct DirectionalLight {
  Eigen::Vector3f towards_light;
  float intensity = 1.f;
};

// The paper's five lights, all aimed at the centre of the head: front, left, right, top,
// and front-below. Intensities sum to ~1.1 with the default ambient.
std::vector<DirectionalLight> paper_five_lights();

struct RenderOptions {
  std::vector<DirectionalLight> lights = paper_five_lights();
  float ambient = 0.12f;
  cv::Vec3f albedo{0.78f, 0.78f, 0.78f};  // BGR in 0..1 where there is no texture
  // Optional BGR texture for the triangles whose UVs are in `texture_tile` (floor(u)).
  const cv::Mat* texture = nullptr;
  int texture_tile = 0;
  // Optional per-triangle flag: only triangles with a non-zero flag are drawn.
  const std::vector<uint8_t>* triangle_mask = nullptr;
  bool cull_backfaces = true;
  cv::Vec3b background{0, 0, 0};
};

struct RenderOutput {
  cv::Mat color;     // CV_8UC3 BGR
  cv::Mat depth;     // CV_32F camera z (cm), +inf where empty
  cv::Mat triangle;  // CV_32S triangle index, -1 where empty
};

// Area-weighted vertex normals (V*3, unit length) over the given triangles.
std::vector<float> vertex_normals(const MeshView& mesh);

RenderOutput render_mesh(const MeshView& mesh, const Camera& camera, const RenderOptions& options);

}  // namespace headcast
