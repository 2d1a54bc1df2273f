// Which jaw handling gives the best pose for a turned head, measured end to end: the ICT
// head (random identities, neutral expression, grey Lambert shading) rendered at known
// angles, dlib's detector and shape predictor run on the render, and the pose solved
// against the NEUTRAL landmark vertices, as for a real user whose identity is unknown.
//
// Measured with 20 identities x yaw +-10..50 x pitch -10/0/10 (roll = pitch/2), 563
// renders with a face found; mean of |yaw err| + |pitch err| + |roll err| in degrees:
//   |yaw| of the render           10     20     30     40     50    all
//   all 68 standard vertices     5.45   7.86  10.39  16.33  23.63  12.12
//   drop the jaw,   turned > 20  5.54  10.45  11.51  12.93  17.90  11.33
//   drop the jaw,   turned > 30  5.45   8.29  11.57  12.88  17.95  10.86
//   drop far side,  turned > 20  5.45   9.75  12.33  12.55  16.16  10.98
//   drop far side,  turned > 30  5.45   8.14  12.72  12.78  16.23  10.77  <- the default
//   near-side substitutes, > 30  5.45   7.89  10.90  16.68  23.84  12.34
//   far-side substitutes,  > 30  5.45   7.94  14.58  22.79  29.65  15.29
// So the jaw still helps up to ~30 deg; beyond, its far half hurts, and the ICT
// substitutes hurt most when used on the far side. On the dlib example photos (20 faces
// with |yaw| > 20) the detected jaw points, against the pose from landmarks 18-68, lie
// closer to the substitutes on the side turned TOWARDS the camera (5.8 vs 7.0 % of the
// box width) but closer to the standard vertices on the far side (5.9 vs 8.6 %): there
// dlib follows the cheek's silhouette, which moves forward, not back towards the ear
// where the substitutes are. This test repeats the decisive part (|yaw| 40-50) small.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "core/landmarks/head_pose.h"
#include "core/landmarks/landmark_detector.h"
#include "core/model/face_model.h"
#include "core/render/rasterizer.h"

namespace headcast {
namespace {

struct Errors {
  double yaw = 0, pitch = 0, roll = 0;
  double total() const { return yaw + pitch + roll; }
};

TEST(JawHandling, TheDefaultBeatsAllPointsAndSubstitutesOnRendersOfTurnedHeads) {
  const FaceModel model = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  const LandmarkModelPoints neutral = LandmarkModelPoints::from_model(model);
  const auto detector = make_dlib_landmark_detector();

  // Skin, neck and eyeballs: the parts a camera sees of a bald head.
  std::vector<uint8_t> mask(model.num_triangles());
  for (int t = 0; t < model.num_triangles(); ++t) {
    const int g = model.geometry_of_polygon(model.triangle_polygon()[t]);
    mask[t] = g == kFace || g == kHeadNeck || g == kEyeballLeft || g == kEyeballRight;
  }
  RenderOptions options;
  options.triangle_mask = &mask;
  options.background = {90, 120, 150};

  const JawHandling kinds[] = {kDefaultJawHandling, JawHandling::kAllPoints,
                               JawHandling::kFarSubstitutes, JawHandling::kNearSubstitutes};
  const char* names[] = {"default", "all points", "far substitutes", "near substitutes"};
  Errors err[4];
  int renders = 0;
  std::mt19937 rng(1);
  std::normal_distribution<float> sd(0, 1);
  for (int id = 0; id < 3; ++id) {
    std::vector<float> coeffs(20, 0.f);
    if (id > 0)
      for (float& c : coeffs) c = sd(rng);
    const std::vector<float> shape = model.shape(coeffs);
    const MeshView mesh{shape.data(), model.num_vertices(), model.triangles().data(),
                        model.num_triangles()};
    for (double yaw : {-50, -40, 40, 50}) {
      const HeadRotation r{yaw, 0, 0};
      const Camera cam = Camera::looking_at_head(640, 480, 53.13, 60, Eigen::Vector3d(0, 0, 5), r);
      const RenderOutput out = render_mesh(mesh, cam, options);
      const auto faces = detector->detect(out.color);
      ASSERT_EQ(faces.size(), 1u) << "identity " << id << " yaw " << yaw;
      const PoseIntrinsics k = PoseIntrinsics::for_image(out.color.size(), cam.fx);
      for (int j = 0; j < 4; ++j) {
        const HeadPose p = estimate_head_pose(faces[0].points, neutral, k, kinds[j]);
        err[j].yaw += std::abs(p.yaw_deg - r.yaw_deg);
        err[j].pitch += std::abs(p.pitch_deg - r.pitch_deg);
        err[j].roll += std::abs(p.roll_deg - r.roll_deg);
      }
      ++renders;
    }
  }
  for (int j = 0; j < 4; ++j) {
    err[j] = {err[j].yaw / renders, err[j].pitch / renders, err[j].roll / renders};
    std::printf("%-17s yaw %.2f  pitch %.2f  roll %.2f deg (mean abs error, %d renders)\n",
                names[j], err[j].yaw, err[j].pitch, err[j].roll, renders);
  }
  const Errors& chosen = err[0];
  for (int j = 1; j < 4; ++j) EXPECT_LT(chosen.total(), err[j].total()) << names[j];
  // dlib on a grey render is off by a few degrees; a wrong convention would be off by tens.
  EXPECT_LT(chosen.yaw, 8.0);
  EXPECT_LT(chosen.pitch, 8.0);
  EXPECT_LT(chosen.roll, 8.0);
}

}  // namespace
}  // namespace headcast
