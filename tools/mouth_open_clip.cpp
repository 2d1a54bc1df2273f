#include "tools/mouth_open_clip.h"

#include <cmath>

#include "core/common/error.h"
#include "core/database/head_database.h"
#include "core/render/head_render.h"
#include "core/model/face_model.h"
#include "core/render/rasterizer.h"
#include "core/texture/skin_texture.h"

namespace headcast {

int MouthOpenScript::num_frames() const {
  if (!(fps > 0) || closed_s < 0 || ramp_s < 0 || open_s < 0 || after_s < 0)
    throw Error("mouth-open script: fps must be positive and durations non-negative");
  return static_cast<int>(std::lround((closed_s + 2 * ramp_s + open_s + after_s) * fps));
}

double MouthOpenScript::jaw_open_at(double t) const {
  auto ramp = [&](double u) { return ramp_s > 0 ? 0.5 - 0.5 * std::cos(M_PI * std::clamp(u / ramp_s, 0.0, 1.0)) : 1.0; };
  const double t_open = closed_s, t_held = t_open + ramp_s, t_close = t_held + open_s;
  if (t < t_open) return 0;
  if (t < t_held) return open_weight * ramp(t - t_open);
  if (t < t_close) return open_weight;
  return open_weight * (1 - ramp(t - t_close));
}

bool MouthOpenScript::held_open(double t) const { return t >= closed_s + ramp_s && t < closed_s + ramp_s + open_s; }
bool MouthOpenScript::closed_after(double t, double settle_s) const {
  return t >= closed_s + 2 * ramp_s + open_s + settle_s;
}

MouthOpenClip::MouthOpenClip(const FaceModel& model, const MouthOpenSetup& setup, const MouthOpenScript& script)
    : model_(model),
      setup_(setup),
      script_(script),
      identity_(sample_database_heads(model, 1, setup.identity_seed)[0].vertices),
      mask_(visible_surface_mask(model)),
      eye_texture_(make_eye_texture(model, 256)),
      uv_(model.uv()) {
  if (setup.width <= 0 || setup.height <= 0 || !(setup.distance_cm > 0))
    throw Error("mouth-open clip: image size and distance must be positive");
  const auto& names = model.expression_names();
  for (int j = 0; j < static_cast<int>(names.size()); ++j)
    if (names[j] == "jawOpen") jaw_open_ = j;
  if (jaw_open_ < 0) throw Error("mouth-open clip: the model has no jawOpen");
  // As synthetic_head_turn.cpp: only the eyeballs sample the iris texture.
  const GeometryRange& left = model.geometries()[kEyeballLeft];
  const GeometryRange& right = model.geometries()[kEyeballRight];
  for (int i = 0; i < model.num_uvs(); ++i) {
    const bool eyeball = (i >= left.uv_first && i <= left.uv_last) || (i >= right.uv_first && i <= right.uv_last);
    if (!eyeball) uv_[2 * i] += 16.f;
  }
}

MouthOpenFrame MouthOpenClip::frame(int index) const {
  const double t = index / script_.fps;
  MouthOpenFrame f;
  f.jaw_open = script_.jaw_open_at(t);
  f.timestamp_us = static_cast<int64_t>(std::llround(t * 1e6));
  std::vector<float> shape = identity_;
  std::vector<float> w(model_.num_expressions(), 0.f);
  w[jaw_open_] = static_cast<float>(f.jaw_open);
  model_.add_expression(w, shape);
  const double fov_deg = 2 * std::atan(0.5 * setup_.width / focal_px()) * 180 / M_PI;
  // Aimed at the expressionless face, so the head stays put while the jaw moves.
  const Camera cam = Camera::looking_at_head(setup_.width, setup_.height, fov_deg, setup_.distance_cm,
                                             face_centre(model_, identity_));
  RenderOptions opt;
  opt.background = setup_.background;
  opt.triangle_mask = &mask_;
  opt.texture = &eye_texture_;
  opt.texture_tile = 0;
  const MeshView mesh{shape.data(), model_.num_vertices(), model_.triangles().data(), model_.num_triangles(),
                      uv_.data(), model_.triangle_uv().data()};
  f.image = render_mesh(mesh, cam, opt).color;
  return f;
}

}  // namespace headcast
