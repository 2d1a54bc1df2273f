// compare_views (core/texture/view_consistency.h) on textured renders: the same person
// under other lights, exposures and head poses is never taken for someone else; another
// identity with another skin is. The head is the identity fitted to the frontal view's
// landmarks (as `headcast reconstruct` does), and the landmarks carry a few pixels of
// noise, as a detector's would.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "core/common/error.h"
#include "core/database/head_database.h"
#include "core/render/head_render.h"
#include "core/fitting/landmark_fit.h"
#include "core/shape/landmark_targets.h"
#include "core/texture/face_uv.h"
#include "core/texture/skin_texture.h"
#include "core/texture/texture_evaluation.h"
#include "core/texture/view_consistency.h"
#include "synthetic_views.h"

namespace headcast {
namespace {

struct Person {
  std::vector<float> head;
  cv::Mat texture;  // empty: the grey albedo
};

// exposure: a gain on the render. 0.8 is the frontal shot's, which leaves the brightest
// skin some headroom, as auto-exposure does; the side shots vary it by +-30%.
struct Shot {
  HeadRotation rotation;
  std::vector<DirectionalLight> lights = paper_five_lights();
  double exposure = 0.8;
};

// A key light from the side and a weak fill: shading quite unlike the five lights.
std::vector<DirectionalLight> side_light(float side) {
  return {{Eigen::Vector3f(0.7f * side, -0.3f, -0.65f).normalized(), 0.75f},
          {Eigen::Vector3f(0, 0, -1), 0.3f}};
}

const FaceUvLayout& layout() {
  static const FaceUvLayout l = face_uv_layout(test::ict_model(), 512);
  return l;
}

Person person(uint64_t identity_seed, const SkinRecipe* recipe) {
  return {sample_database_heads(test::ict_model(), 1, identity_seed)[0].vertices,
          recipe ? make_skin_texture(layout(), *recipe) : cv::Mat()};
}

// The render (640x480, 40 degrees, 55 cm) and its landmarks with +-2 px of noise.
TextureView shoot(const Person& p, const Shot& s, uint32_t noise_seed) {
  const FaceModel& m = test::ict_model();
  const Camera cam = Camera::looking_at_head(640, 480, 40, 55, face_centre(m, p.head), s.rotation);
  RenderOptions o;
  o.background = cv::Vec3b(120, 110, 90);
  o.lights = s.lights;
  TextureView v;
  if (p.texture.empty()) {
    HeadRenderSetup setup;
    setup.width = 640, setup.height = 480, setup.horizontal_fov_deg = 40, setup.distance_cm = 55;
    setup.rotation = s.rotation;
    setup.options = o;
    v.image = render_head(m, p.head, setup, visible_surface_mask(m)).image;
  } else {
    v.image = render_textured_head(m, p.head, p.texture, cam, o);
  }
  if (s.exposure != 1) v.image.convertTo(v.image, CV_8UC3, s.exposure);
  std::mt19937 rng(noise_seed);
  std::uniform_real_distribution<float> noise(-2.f, 2.f);
  for (int i = 0; i < kNumLandmarks; ++i) {
    const int vi = m.landmark_vertices()[i];
    const Eigen::Vector2d px =
        cam.project(Eigen::Vector3d(p.head[3 * vi], p.head[3 * vi + 1], p.head[3 * vi + 2]));
    v.landmarks[i] = cv::Point2f(static_cast<float>(px.x()) + noise(rng),
                                 static_cast<float>(px.y()) + noise(rng));
  }
  return v;
}

void set_camera(TextureView& v, const std::vector<float>& mesh) {
  const PoseIntrinsics k = PoseIntrinsics::for_image(v.image.size());
  const LandmarkTargets t = landmark_targets(mesh, test::ict_model().landmark_vertices(),
                                             v.landmarks, k, v.image.cols, v.image.rows);
  v.camera = t.camera;
  v.yaw_deg = t.rotation.yaw_deg;
}

// The frontal view of `ref` and the head fitted to its landmarks, against each side shot.
std::vector<ViewConsistency> compare(const Person& ref, const Person& side,
                                     const std::vector<Shot>& shots) {
  const FaceModel& m = test::ict_model();
  TextureView frontal = shoot(ref, Shot{}, 1);
  const LandmarkFitter fitter(m);
  const std::vector<float> mesh = fitter.shape(
      fitter.fit({FaceView::of_points(frontal.image, frontal.landmarks, PoseIntrinsics::for_image(frontal.image.size()))}, {})
          .coeffs);
  set_camera(frontal, mesh);
  std::vector<ViewConsistency> out;
  uint32_t seed = 2;
  for (const Shot& s : shots) {
    TextureView v = shoot(side, s, seed++);
    set_camera(v, mesh);
    out.push_back(compare_views(m, mesh, frontal, v));
  }
  return out;
}

SkinRecipe freckled() { return test::ground_truth_recipe(); }
SkinRecipe pale() {
  SkinRecipe r;
  r.base = cv::Vec3b(150, 170, 225);
  r.cheeks = cv::Vec3b(140, 140, 230);
  r.seed = 5;
  return r;
}
SkinRecipe dark() {
  SkinRecipe r;
  r.base = cv::Vec3b(60, 85, 125);
  r.lips = cv::Vec3b(70, 70, 120);
  r.seed = 9;
  return r;
}

const std::vector<Shot>& varied_shots() {
  static const std::vector<Shot> shots{
      {{30, 0, 0}},
      {{-30, 0, 0}, side_light(1), 0.8 * 1.3},
      {{25, 5, 0}, side_light(-1), 0.8 * 0.7},
      {{-35, -5, 0}, paper_five_lights(), 0.8 * 0.7},
      {{35, 5, 0},
       {{Eigen::Vector3f(0.f, -0.8f, -0.6f).normalized(), 0.7f},
        {Eigen::Vector3f(0, 0, -1), 0.35f}},
       0.8 * 1.3},
  };
  return shots;
}

TEST(ViewConsistency, TheSamePersonUnderOtherLightsExposuresAndPosesIsNotFlagged) {
  const SkinRecipe r = freckled();
  const Person a = person(4242, &r);
  const ViewConsistencyParams p;
  for (const ViewConsistency& c : compare(a, a, varied_shots())) {
    EXPECT_TRUE(c.same_person) << "score " << c.score;
    EXPECT_GE(c.points, p.min_points);
    // Well below the threshold, not just under it.
    EXPECT_LT(c.score, p.max_score - 0.2)
        << "chroma " << c.chroma_distance << " ncc " << c.chroma_ncc << " albedo " << c.albedo_ncc;
    EXPECT_LT(c.chroma_distance, 8);
  }
}

TEST(ViewConsistency, AGreyPersonIsNotFlaggedForHavingNoColourPattern) {
  const Person grey = person(4242, nullptr);
  for (const ViewConsistency& c :
       compare(grey, grey, {varied_shots()[0], varied_shots()[1], varied_shots()[2]})) {
    EXPECT_TRUE(c.same_person) << "score " << c.score;
    EXPECT_LT(c.chroma_sd, ViewConsistencyParams{}.min_chroma_sd);
    EXPECT_EQ(c.chroma_ncc, 1);
    EXPECT_LT(c.chroma_distance, 1);
  }
}

TEST(ViewConsistency, AnotherIdentityWithAnotherSkinIsFlagged) {
  const SkinRecipe ra = freckled(), rb = pale(), rc = dark();
  const Person a = person(4242, &ra), b = person(101, &rb), c = person(202, &rc);
  const std::vector<Shot> shots{varied_shots()[0], varied_shots()[1], varied_shots()[3]};
  for (const auto& [ref, side] :
       {std::pair{&a, &b}, std::pair{&a, &c}, std::pair{&b, &a}, std::pair{&c, &b}}) {
    for (const ViewConsistency& v : compare(*ref, *side, shots)) {
      EXPECT_FALSE(v.same_person) << "score " << v.score << " chroma " << v.chroma_distance
                                  << " ncc " << v.chroma_ncc << " albedo " << v.albedo_ncc;
      EXPECT_GT(v.score, ViewConsistencyParams{}.max_score + 0.2);
    }
  }
}

TEST(ViewConsistency, TooFewCommonPointsGiveNoVerdict) {
  const SkinRecipe ra = freckled(), rb = dark();
  const Person a = person(4242, &ra), b = person(101, &rb);
  ViewConsistencyParams p;
  p.min_points = 100000;
  const FaceModel& m = test::ict_model();
  TextureView f = shoot(a, Shot{}, 1), s = shoot(b, varied_shots()[0], 2);
  set_camera(f, a.head);
  set_camera(s, a.head);
  const ViewConsistency c = compare_views(m, a.head, f, s, p);
  EXPECT_TRUE(c.same_person);
  EXPECT_EQ(c.score, 0);
  EXPECT_GT(c.points, 500);
}

TEST(ViewConsistency, BadInputIsAnError) {
  const SkinRecipe r = freckled();
  const Person a = person(4242, &r);
  TextureView f = shoot(a, Shot{}, 1);
  set_camera(f, a.head);
  EXPECT_THROW(compare_views(test::ict_model(), std::vector<float>(9, 0.f), f, f), Error);
  TextureView grey = f;
  cv::cvtColor(f.image, grey.image, cv::COLOR_BGR2GRAY);
  EXPECT_THROW(compare_views(test::ict_model(), a.head, f, grey), Error);
}

}  // namespace
}  // namespace headcast
