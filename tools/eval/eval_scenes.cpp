#include "tools/eval/eval_scenes.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/database/head_database.h"
#include "core/render/head_render.h"
#include "core/model/face_model.h"
#include "core/shape/landmark_targets.h"
#include "core/texture/texture_builder.h"
#include "core/texture/texture_evaluation.h"
#include "tools/eval/eval_random.h"
#include "tools/eval/photo_faces.h"
#include "tools/eval/surrey_model.h"
#include "tools/eval/surrey_texture.h"

namespace headcast::eval {
namespace {

constexpr double kDegToRad = M_PI / 180;
constexpr int kIctNarrowFaceLast = 6705;  // ICT narrow face area: vertices 0..6705
constexpr int kIctTextureSize = 1024;     // 640x480 frames need no more (TextureParams)
constexpr int kSfmTextureSize = 512;
// NoW's 7 landmarks, 1-based iBUG (the same as now_error.h's kNowLandmarkIbug).
constexpr int kNowIbug[7] = {37, 40, 43, 46, 31, 49, 55};

Eigen::Vector3d vertex(const std::vector<float>& x, int v) {
  return Eigen::Vector3d(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
}

// Vertices within kScanRadiusMm of the nose tip, and the NoW landmarks (all in mm).
void set_truth_points(EvalSubject& s, const std::vector<float>& all_mm) {
  const Eigen::Vector3d nose = vertex(all_mm, s.mesh.landmark_vertex[30]);
  const std::vector<float>& v = s.truth.vertices_mm;
  for (size_t i = 0; i < v.size(); i += 3) {
    const Eigen::Vector3d p(v[i], v[i + 1], v[i + 2]);
    if ((p - nose).norm() <= kScanRadiusMm)
      s.scan_points_mm.insert(s.scan_points_mm.end(), {v[i], v[i + 1], v[i + 2]});
  }
  for (int j = 0; j < 7; ++j)
    s.now_landmarks_mm[j] = vertex(all_mm, s.mesh.landmark_vertex[kNowIbug[j] - 1]);
}

cv::Vec3b background(EvalRandom& rng) {
  cv::Vec3b b;
  const int base[3] = {120, 110, 90};
  for (int c = 0; c < 3; ++c) b[c] = cv::saturate_cast<uchar>(base[c] + rng.uniform(-20, 20));
  return b;
}

// The eye colours of the in-model test heads: one of these per head, so that the avatar's
// eyes must come from its views (eye_colour.h) to match, not from the default that also
// painted the heads before.
const EyeColours& test_eye_colours(uint64_t subject_seed) {
  static const std::vector<EyeColours> palette = [] {
    std::vector<EyeColours> p;
    for (const cv::Vec3b& iris : {cv::Vec3b(45, 70, 105), cv::Vec3b(25, 40, 60), cv::Vec3b(45, 95, 120),
                                 cv::Vec3b(75, 120, 95), cv::Vec3b(150, 115, 75), cv::Vec3b(125, 125, 115)}) {
      EyeColours c;
      c.iris = iris;
      p.push_back(c);
    }
    return p;
  }();
  EvalRandom rng(subject_seed ^ 0x1a15c0105ull);
  return palette[rng.below(static_cast<int>(palette.size()))];
}

EvalSubject ict_subject(const FaceModel& m, const TextureBuilder& builder,
                        const std::vector<float>& x, const PhotoFace& photo,
                        const std::vector<uint8_t>& visible, const EyeColours& eyes) {
  EvalSubject s;
  s.photo = photo.name;
  s.mesh.vertices_cm = x;
  s.mesh.triangles = m.triangles();
  s.mesh.triangle_mask = visible;
  for (int i = 0; i < 68; ++i) s.mesh.landmark_vertex[i] = m.landmark_vertices()[i];
  s.mesh.face_centre_cm = face_centre(m, x);

  TextureView view;
  view.image = photo.image;
  view.landmarks = photo.landmarks;
  const cv::Size size = photo.image.size();
  const LandmarkTargets t =
      landmark_targets(x, m.landmark_vertices(), photo.landmarks, PoseIntrinsics::for_image(size),
                       size.width, size.height);
  view.camera = t.camera;
  view.yaw_deg = t.rotation.yaw_deg;
  TextureResult tex = builder.build(x, {view});
  tex.eyes_bgr = make_eye_texture(m, tex.eyes_bgr.rows, eyes);
  TextureAtlas atlas = texture_atlas(m, tex);
  s.mesh.texture = atlas.bgr;
  s.mesh.uv = std::move(atlas.uv);
  s.mesh.triangle_uv = m.triangle_uv();
  s.mesh.albedo = atlas.albedo;

  // Truth: the narrow face area of the Face geometry, compacted.
  std::vector<int> remap(m.num_vertices(), -1);
  const std::vector<int32_t>& tri = m.triangles();
  for (int f = 0; f < m.num_triangles(); ++f) {
    if (m.geometry_of_polygon(m.triangle_polygon()[f]) != kFace) continue;
    const int* idx = tri.data() + 3 * f;
    if (idx[0] > kIctNarrowFaceLast || idx[1] > kIctNarrowFaceLast || idx[2] > kIctNarrowFaceLast)
      continue;
    for (int j = 0; j < 3; ++j) {
      if (remap[idx[j]] < 0) {
        remap[idx[j]] = int(s.truth.vertices_mm.size() / 3);
        for (int c = 0; c < 3; ++c) s.truth.vertices_mm.push_back(10.f * x[3 * idx[j] + c]);
      }
      s.truth.triangles.push_back(remap[idx[j]]);
    }
  }
  std::vector<float> mm(x.size());
  for (size_t i = 0; i < x.size(); ++i) mm[i] = 10.f * x[i];
  set_truth_points(s, mm);
  return s;
}

}  // namespace

EvalLighting varied_lighting(uint64_t seed) {
  EvalRandom rng(seed);
  EvalLighting l;
  for (DirectionalLight& light : l.lights) {
    light.intensity *= float(rng.uniform(0.6, 1.4));
    const Eigen::Vector3f d = light.towards_light.normalized();
    Eigen::Vector3f r(float(rng.normal()), float(rng.normal()), float(rng.normal()));
    r -= r.dot(d) * d;
    if (r.norm() < 1e-6f) continue;
    const float a = float(rng.uniform(0, 20) * kDegToRad);
    light.towards_light = (std::cos(a) * d + std::sin(a) * r.normalized()).normalized();
  }
  l.ambient = float(rng.uniform(0.08, 0.18));
  return l;
}

EvalFrame EvalSubject::render(const HeadRotation& rotation, const EvalLighting& lighting,
                              double focal_scale) const {
  EvalFrame f;
  f.rotation = rotation;
  f.intrinsics = PoseIntrinsics::for_image(cv::Size(kWidth, kHeight), focal_scale * kWidth);
  f.camera = Camera::looking_at_head(kWidth, kHeight, 90, focal_scale * kDistanceCm,
                                     mesh.face_centre_cm, rotation);
  f.camera.fx = f.intrinsics.fx;
  f.camera.fy = f.intrinsics.fy;
  f.camera.cx = f.intrinsics.cx;
  f.camera.cy = f.intrinsics.cy;
  RenderOptions opt;
  opt.lights = lighting.lights;
  opt.ambient = lighting.ambient;
  opt.albedo = mesh.albedo;
  opt.texture = mesh.texture.empty() ? nullptr : &mesh.texture;
  opt.texture_tile = 0;
  opt.triangle_mask = mesh.triangle_mask.empty() ? nullptr : &mesh.triangle_mask;
  opt.background = mesh.background;
  const MeshView view{mesh.vertices_cm.data(), int(mesh.vertices_cm.size() / 3),
                      mesh.triangles.data(),   int(mesh.triangles.size() / 3),
                      mesh.uv.data(),          mesh.triangle_uv.data()};
  f.image = render_mesh(view, f.camera, opt).color;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < 68; ++i) {
    f.defined[i] = mesh.landmark_vertex[i] >= 0;
    if (!f.defined[i]) {
      f.landmarks[i] = cv::Point2f(nan, nan);
      continue;
    }
    const Eigen::Vector2d p = f.camera.project(vertex(mesh.vertices_cm, mesh.landmark_vertex[i]));
    f.landmarks[i] = cv::Point2f(float(p.x()), float(p.y()));
  }
  return f;
}

std::vector<EvalSubject> in_model_subjects(const FaceModel& model, LandmarkDetector& detector,
                                           int n, uint64_t seed) {
  if (n < 0) throw Error("eval scenes: the number of subjects must not be negative");
  std::vector<EvalSubject> out;
  if (n == 0) return out;
  TextureParams params;
  params.size = kIctTextureSize;
  // The test heads stay what they were when the figures began: the product's texture
  // changes (here: the fill's tone continuation, the narrower band around enclosed gaps) must not change the heads it is judged on.
  params.fill_tone.enabled = false;
  params.inner_feather = params.feather;
  params.eye_colours_from_photo = false;  // each head's own (test_eye_colours)
  params.hair.enabled = false;            // the test heads are bald
  const TextureBuilder builder(model, params);
  const std::vector<uint8_t> visible = visible_surface_mask(model);
  const std::vector<DatabaseHead> heads = sample_database_heads(model, n, seed);
  EvalRandom rng(seed);
  for (int k = 0; k < n; ++k) {
    const uint64_t subject_seed = rng.next_seed();
    EvalRandom sr(subject_seed);
    // A few expressions at small weights: the face is not exactly the neutral identity.
    std::vector<float> weights(model.num_expressions(), 0.f);
    for (int j = 0; j < 3; ++j)
      weights[sr.below(model.num_expressions())] = float(sr.uniform(0, 0.3));
    std::vector<float> x = heads[k].vertices;
    model.add_expression(weights, x);
    EvalSubject s =
        ict_subject(model, builder, x, photo_face(k % num_photo_faces(), detector), visible,
                    test_eye_colours(subject_seed));
    s.name = "ict-" + std::to_string(seed) + "-" + std::to_string(k);
    s.seed = subject_seed;
    s.mesh.background = background(sr);
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<EvalSubject> out_of_model_subjects(const SurreyModel& sfm, LandmarkDetector& detector,
                                               int n, uint64_t seed) {
  if (n < 0) throw Error("eval scenes: the number of subjects must not be negative");
  std::vector<EvalSubject> out;
  EvalRandom rng(seed);
  for (int k = 0; k < n; ++k) {
    EvalSubject s;
    s.name = "sfm-" + std::to_string(seed) + "-" + std::to_string(k);
    s.out_of_model = true;
    s.seed = rng.next_seed();
    EvalRandom sr(s.seed);
    const std::vector<float> mm = sfm.sample_mm(sample_surrey_coefficients(sr.next_seed()));
    s.mesh.vertices_cm = surrey_to_model_cm(mm);
    s.mesh.triangles = sfm.triangles();
    s.mesh.triangle_uv = sfm.triangles();  // one UV per vertex
    s.mesh.uv = sfm.uv_obj();
    s.mesh.landmark_vertex = sfm.landmark_vertices();
    int defined = 0;
    for (int i = 0; i < 68; ++i)
      if (sfm.landmark_defined(i))
        s.mesh.face_centre_cm += vertex(s.mesh.vertices_cm, sfm.landmark_vertices()[i]), ++defined;
    s.mesh.face_centre_cm /= defined;
    const PhotoFace& photo = photo_face((k + 4) % num_photo_faces(), detector);
    const SurreyTexture tex = bake_surrey_texture(sfm, s.mesh.vertices_cm, photo, kSfmTextureSize);
    s.photo = photo.name;
    s.mesh.texture = tex.bgr;
    s.mesh.albedo = cv::Vec3f(tex.skin[0], tex.skin[1], tex.skin[2]) / 255.f;
    s.mesh.background = background(sr);
    s.truth.vertices_mm = mm;
    s.truth.triangles = sfm.triangles();
    set_truth_points(s, mm);
    out.push_back(std::move(s));
  }
  return out;
}

void add_open_smile(const FaceModel& model, std::vector<float>& vertices_cm) {
  std::vector<float> w(model.num_expressions(), 0.f);
  for (int j = 0; j < model.num_expressions(); ++j) {
    const std::string& name = model.expression_names()[j];
    if (name == "mouthSmile_L" || name == "mouthSmile_R") w[j] = 0.7f;
    if (name == "jawOpen") w[j] = 0.5f;
  }
  model.add_expression(w, vertices_cm);
}

std::vector<EvalStill> standard_views(const EvalSubject& subject) {
  EvalRandom rng(subject.seed ^ 0x9e3779b97f4a7c15ull);
  std::vector<EvalStill> out;
  for (const Slot slot : {Slot::kFrontal, Slot::kLeft, Slot::kRight}) {
    HeadRotation r;
    r.yaw_deg = slot == Slot::kFrontal ? 0 : slot == Slot::kLeft ? -30 : 30;
    r.pitch_deg = rng.uniform(-3, 3);
    r.roll_deg = rng.uniform(-3, 3);
    EvalStill still;
    still.slot = slot;
    still.lighting = varied_lighting(rng.next_seed());
    still.frame = subject.render(r, still.lighting);
    out.push_back(std::move(still));
  }
  return out;
}

void write_stills(const std::string& dir, const EvalSubject& subject,
                  const std::vector<EvalStill>& stills) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error("eval scenes: cannot create " + dir + ": " + ec.message());
  nlohmann::json j;
  j["name"] = subject.name;
  j["out_of_model"] = subject.out_of_model;
  j["photo"] = subject.photo;
  j["units"] = "camera translation in cm; model frame +x subject's left, +y up, +z out of the face";
  j["stills"] = nlohmann::json::array();
  for (const EvalStill& s : stills) {
    const EvalFrame& f = s.frame;
    const std::string file = subject.name + "_" + slot_name(s.slot) + ".png";
    if (!cv::imwrite(dir + "/" + file, f.image))
      throw Error("eval scenes: cannot write " + dir + "/" + file);
    nlohmann::json st;
    st["slot"] = slot_name(s.slot);
    st["image"] = file;
    st["yaw_deg"] = f.rotation.yaw_deg;
    st["pitch_deg"] = f.rotation.pitch_deg;
    st["roll_deg"] = f.rotation.roll_deg;
    st["intrinsics"] = {{"width", f.camera.width}, {"height", f.camera.height},
                        {"fx", f.intrinsics.fx},   {"fy", f.intrinsics.fy},
                        {"cx", f.intrinsics.cx},   {"cy", f.intrinsics.cy}};
    nlohmann::json rows = nlohmann::json::array();
    for (int r = 0; r < 3; ++r)
      rows.push_back({f.camera.R(r, 0), f.camera.R(r, 1), f.camera.R(r, 2)});
    st["camera_from_model"] = rows;
    st["translation_cm"] = {f.camera.t.x(), f.camera.t.y(), f.camera.t.z()};
    nlohmann::json lm = nlohmann::json::array();
    for (int i = 0; i < 68; ++i)
      lm.push_back(f.defined[i] ? nlohmann::json{f.landmarks[i].x, f.landmarks[i].y}
                                : nlohmann::json(nullptr));
    st["landmarks"] = lm;
    j["stills"].push_back(st);
  }
  std::ofstream out(dir + "/" + subject.name + ".json");
  out << j.dump(1) << "\n";
  if (!out) throw Error("eval scenes: cannot write " + dir + "/" + subject.name + ".json");
}

}  // namespace headcast::eval
