#include "core/render/camera.h"

#include <gtest/gtest.h>

namespace headcast {
namespace {

TEST(HeadRotation, RoundTripsThroughTheMatrix) {
  for (const HeadRotation r : {HeadRotation{30, 0, 0}, HeadRotation{-30, 10, -5},
                               HeadRotation{12.5, -20, 15}, HeadRotation{0, 0, 0}}) {
    const HeadRotation back = head_rotation_from_matrix(head_rotation_matrix(r));
    EXPECT_NEAR(back.yaw_deg, r.yaw_deg, 1e-9);
    EXPECT_NEAR(back.pitch_deg, r.pitch_deg, 1e-9);
    EXPECT_NEAR(back.roll_deg, r.roll_deg, 1e-9);
  }
}

TEST(HeadRotation, SignConventionsAsDocumented) {
  const Eigen::Vector3d nose(0, 0, 10), left_cheek(5, 0, 0);
  // Positive yaw: the nose moves towards the subject's left (+x, image right).
  EXPECT_GT((head_rotation_matrix({30, 0, 0}) * nose).x(), 4.0);
  // Positive pitch: the nose moves up.
  EXPECT_GT((head_rotation_matrix({0, 20, 0}) * nose).y(), 3.0);
  // Positive roll: the subject's left side (+x) moves up, counter-clockwise in the image.
  EXPECT_GT((head_rotation_matrix({0, 0, 20}) * left_cheek).y(), 1.0);
}

TEST(Camera, FrontalCameraPutsTheSubjectsLeftOnImageRight) {
  const Camera cam = Camera::looking_at_head(640, 480, 40, 60, Eigen::Vector3d::Zero());
  const Eigen::Vector2d centre = cam.project(Eigen::Vector3d::Zero());
  EXPECT_NEAR(centre.x(), 320, 1e-9);
  EXPECT_NEAR(centre.y(), 240, 1e-9);
  EXPECT_GT(cam.project(Eigen::Vector3d(5, 0, 0)).x(), 320);  // subject's left -> right
  EXPECT_LT(cam.project(Eigen::Vector3d(0, 5, 0)).y(), 240);  // up -> smaller row
  // The nose (towards the camera) is magnified by perspective.
  EXPECT_GT(cam.project(Eigen::Vector3d(5, 0, 10)).x(), cam.project(Eigen::Vector3d(5, 0, 0)).x());
}

}  // namespace
}  // namespace headcast
