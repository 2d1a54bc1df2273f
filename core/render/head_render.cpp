#include "core/render/head_render.h"

#include "core/model/face_model.h"

namespace headcast {

std::vector<uint8_t> visible_surface_mask(const FaceModel& m) {
  std::vector<uint8_t> mask(m.num_triangles(), 0);
  for (int t = 0; t < m.num_triangles(); ++t) {
    const int g = m.geometry_of_polygon(m.triangle_polygon()[t]);
    mask[t] = (g >= kFace && g <= kEyeSocketRight) || g == kEyeballLeft || g == kEyeballRight;
  }
  return mask;
}

Eigen::Vector3d face_centre(const FaceModel& m, const std::vector<float>& x) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int v : m.landmark_vertices()) c += Eigen::Vector3d(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
  return c / kNumLandmarks;
}

HeadRender render_head(const FaceModel& m, const std::vector<float>& x, const HeadRenderSetup& s,
                       const std::vector<uint8_t>& triangle_mask) {
  HeadRender out;
  out.camera = Camera::looking_at_head(s.width, s.height, s.horizontal_fov_deg, s.distance_cm,
                                       face_centre(m, x), s.rotation);
  RenderOptions opt = s.options;
  opt.triangle_mask = &triangle_mask;
  const MeshView mesh{x.data(), m.num_vertices(), m.triangles().data(), m.num_triangles(),
                      m.uv().data(), m.triangle_uv().data()};
  out.image = render_mesh(mesh, out.camera, opt).color;
  for (int i = 0; i < kNumLandmarks; ++i) {
    const int v = m.landmark_vertices()[i];
    const Eigen::Vector2d p = out.camera.project(Eigen::Vector3d(x[3 * v], x[3 * v + 1], x[3 * v + 2]));
    out.landmarks[i] = cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  return out;
}

}  // namespace headcast
