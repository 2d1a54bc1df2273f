#pragma once
// A head seen from the front and at -30 / +30 degrees yaw by a 640x480 camera 55 cm away
// (50 degree field of view), with the exact projections of its 68 landmark vertices and,
// given a table, of the 468 mesh points: the shape tests' views, free of detector error.
#include <vector>

#include "core/landmarks/face_view.h"
#include "core/landmarks/mesh_ict_correspondence.h"
#include "core/model/face_model.h"
#include "core/render/head_render.h"

namespace headcast::testing {

// The camera of the exact views at one yaw.
inline HeadRenderSetup exact_view_setup(double yaw_deg) {
  HeadRenderSetup s;
  s.width = 640;
  s.height = 480;
  s.horizontal_fov_deg = 50;
  s.distance_cm = 55;
  s.rotation.yaw_deg = yaw_deg;
  return s;
}

inline std::vector<FaceView> exact_views(const FaceModel& model, const std::vector<float>& shape,
                                         const std::vector<uint8_t>& mask,
                                         const MeshIctCorrespondence* table = nullptr) {
  std::vector<FaceView> views;
  const std::vector<Eigen::Vector3d> dense =
      table ? table->points(shape) : std::vector<Eigen::Vector3d>{};
  for (double yaw : {0.0, -30.0, 30.0}) {
    const HeadRender r = render_head(model, shape, exact_view_setup(yaw), mask);
    views.push_back(FaceView::of_points(r.image, r.landmarks,
                                        {r.camera.fx, r.camera.fy, r.camera.cx, r.camera.cy}));
    views.back().landmarks.jaw_follows_outline = false;  // fixed vertices, not the outline
    for (const Eigen::Vector3d& p : dense) {
      const Eigen::Vector2d q = r.camera.project(p);
      views.back().landmarks.mesh468.emplace_back(float(q.x()), float(q.y()), 0.f);
    }
  }
  return views;
}

}  // namespace headcast::testing
