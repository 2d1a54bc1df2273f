#include "synthetic_views.h"

#include "core/database/head_database.h"
#include "core/shape/landmark_targets.h"
#include "core/texture/face_uv.h"
#include "core/texture/skin_texture.h"
#include "core/texture/texture_evaluation.h"

namespace headcast::test {

const FaceModel& ict_model() {
  static const FaceModel model = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return model;
}

SkinRecipe ground_truth_recipe() {
  SkinRecipe r;
  r.base = cv::Vec3b(105, 135, 185);
  r.cheeks = cv::Vec3b(100, 110, 200);
  r.freckles = 3000;
  r.pores = 0.05f;
  r.blotch = 0.06f;
  r.seed = 77;
  return r;
}

SyntheticHead synthetic_head(int texture_size) {
  const FaceModel& m = ict_model();
  SyntheticHead h;
  h.truth = sample_database_heads(m, 1, 4242)[0].vertices;
  h.texture = make_skin_texture(face_uv_layout(m, texture_size), ground_truth_recipe());
  return h;
}

Landmarks2d exact_landmarks(const FaceModel& m, const std::vector<float>& x, const Camera& cam) {
  Landmarks2d out;
  for (int i = 0; i < kNumLandmarks; ++i) {
    const int vi = m.landmark_vertices()[i];
    const Eigen::Vector2d p = cam.project(Eigen::Vector3d(x[3 * vi], x[3 * vi + 1], x[3 * vi + 2]));
    out[i] = cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  return out;
}

std::vector<TextureView> render_views(const SyntheticHead& head, const std::vector<HeadRotation>& rotations,
                                      const std::vector<float>& mesh) {
  const FaceModel& m = ict_model();
  std::vector<TextureView> out;
  for (const HeadRotation& r : rotations) {
    const Camera cam = Camera::looking_at_head(640, 480, 40, 55, face_centre(m, head.truth), r);
    RenderOptions lit;
    lit.background = cv::Vec3b(120, 110, 90);
    TextureView v;
    v.image = render_textured_head(m, head.truth, head.texture, cam, lit);
    v.landmarks = exact_landmarks(m, head.truth, cam);
    const PoseIntrinsics k{cam.fx, cam.fy, cam.cx, cam.cy};
    const LandmarkTargets t = landmark_targets(mesh, m.landmark_vertices(), v.landmarks, k, cam.width, cam.height);
    v.camera = t.camera;
    v.yaw_deg = t.rotation.yaw_deg;
    out.push_back(v);
  }
  return out;
}

}  // namespace headcast::test
