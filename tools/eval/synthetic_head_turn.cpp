#include "tools/eval/synthetic_head_turn.h"

#include <cmath>

#include "core/common/error.h"
#include "core/database/head_database.h"
#include "core/model/face_model.h"
#include "core/texture/skin_texture.h"

namespace headcast {

int HeadTurnScript::num_frames() const {
  if (!(fps > 0) || hold_s < 0 || sweep_s < 0)
    throw Error("head-turn script: fps must be positive and durations non-negative");
  return int(std::lround((hold_s + sweep_s) * fps));
}

HeadRotation HeadTurnScript::pose_at(double t) const {
  if (t <= hold_s || sweep_s <= 0) return {};
  const double s = std::min(t - hold_s, sweep_s);
  const double u = s / sweep_s;
  HeadRotation r;
  r.yaw_deg = -max_yaw_deg * std::sin(2 * M_PI * u);
  // Starts at 0 with the sweep so that the hold stays exactly frontal.
  r.pitch_deg = pitch_period_s > 0 ? pitch_wobble_deg * std::sin(2 * M_PI * s / pitch_period_s) : 0;
  return r;
}

std::vector<HeadTurnFrame> head_turn_frames(const HeadTurnScript& script) {
  std::vector<HeadTurnFrame> frames(script.num_frames());
  for (int i = 0; i < int(frames.size()); ++i) {
    const double t = i / script.fps;
    frames[i] = {i, int64_t(std::llround(t * 1e6)), script.pose_at(t)};
  }
  return frames;
}

SyntheticSubject::SyntheticSubject(const FaceModel& model, const SubjectSetup& setup)
    : model_(model),
      setup_(setup),
      vertices_(sample_database_heads(model, 1, setup.identity_seed)[0].vertices),
      mask_(visible_surface_mask(model)),
      eye_texture_(make_eye_texture(model, 256)),
      uv_(model.uv()) {
  if (setup.width <= 0 || setup.height <= 0 || !(setup.distance_cm > 0))
    throw Error("synthetic subject: image size and distance must be positive");
  const GeometryRange& left = model.geometries()[kEyeballLeft];
  const GeometryRange& right = model.geometries()[kEyeballRight];
  for (int i = 0; i < model.num_uvs(); ++i) {
    const bool eyeball = (i >= left.uv_first && i <= left.uv_last) || (i >= right.uv_first && i <= right.uv_last);
    if (!eyeball) uv_[2 * i] += 16.f;  // a tile the renderer does not texture
  }
}

HeadRender SyntheticSubject::render(const HeadRotation& rotation) const {
  const double fov_deg = 2 * std::atan(0.5 * setup_.width / focal_px()) * 180 / M_PI;
  HeadRender out;
  out.camera = Camera::looking_at_head(setup_.width, setup_.height, fov_deg, setup_.distance_cm,
                                       face_centre(model_, vertices_), rotation);
  out.camera.cx += setup_.image_offset.x;
  out.camera.cy += setup_.image_offset.y;
  RenderOptions opt;
  opt.background = setup_.background;
  opt.triangle_mask = &mask_;
  opt.texture = &eye_texture_;
  opt.texture_tile = 0;
  const MeshView mesh{vertices_.data(), model_.num_vertices(), model_.triangles().data(),
                      model_.num_triangles(), uv_.data(), model_.triangle_uv().data()};
  out.image = render_mesh(mesh, out.camera, opt).color;
  for (int i = 0; i < kNumLandmarks; ++i) {
    const int v = model_.landmark_vertices()[i];
    const Eigen::Vector2d p = out.camera.project(
        Eigen::Vector3d(vertices_[3 * v], vertices_[3 * v + 1], vertices_[3 * v + 2]));
    out.landmarks[i] = cv::Point2f(float(p.x()), float(p.y()));
  }
  return out;
}

}  // namespace headcast
