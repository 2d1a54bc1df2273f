#include "tools/eval/now_ict.h"

#include <string>

#include "core/common/error.h"
#include "core/model/face_model.h"
#include "tools/eval/now_error.h"

namespace headcast::eval {

std::vector<Eigen::Vector3d> ict_vertices_mm(const std::vector<float>& vertices_cm) {
  if (vertices_cm.size() % 3 != 0) {
    throw Error("ICT vertices come as V*3 floats, but got " + std::to_string(vertices_cm.size()) +
                ".");
  }
  std::vector<Eigen::Vector3d> mm(vertices_cm.size() / 3);
  for (size_t v = 0; v < mm.size(); ++v) {
    mm[v] =
        10.0 * Eigen::Vector3d(vertices_cm[3 * v], vertices_cm[3 * v + 1], vertices_cm[3 * v + 2]);
  }
  return mm;
}

TriangleMesh ict_surface_mm(const FaceModel& model, const std::vector<float>& vertices_cm,
                            const std::vector<uint8_t>& triangle_mask) {
  if (vertices_cm.size() != static_cast<size_t>(model.num_vertices()) * 3) {
    throw Error("The head has " + std::to_string(vertices_cm.size()) + " vertex floats, but the " +
                "model needs " + std::to_string(model.num_vertices() * 3) + ".");
  }
  const int t_count = model.num_triangles();
  if (!triangle_mask.empty() && triangle_mask.size() != static_cast<size_t>(t_count)) {
    throw Error("The triangle mask has " + std::to_string(triangle_mask.size()) +
                " entries, but the model has " + std::to_string(t_count) + " triangles.");
  }
  TriangleMesh mesh;
  mesh.vertices = ict_vertices_mm(vertices_cm);
  const std::vector<int32_t>& tris = model.triangles();
  for (int t = 0; t < t_count; ++t) {
    if (!triangle_mask.empty() && !triangle_mask[t]) continue;
    mesh.triangles.push_back({tris[3 * t], tris[3 * t + 1], tris[3 * t + 2]});
  }
  return mesh;
}

std::vector<Eigen::Vector3d> now_landmark_points(const FaceModel& model,
                                                 const std::vector<Eigen::Vector3d>& vertices_mm) {
  if (vertices_mm.size() != static_cast<size_t>(model.num_vertices())) {
    throw Error("The head has " + std::to_string(vertices_mm.size()) + " vertices, but the " +
                "model has " + std::to_string(model.num_vertices()) + ".");
  }
  std::vector<Eigen::Vector3d> points;
  for (int ibug : kNowLandmarkIbug)
    points.push_back(vertices_mm[model.landmark_vertices()[ibug - 1]]);
  return points;
}

}  // namespace headcast::eval
