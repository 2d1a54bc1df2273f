// texture_view's camera: where the texture stage believes the head sits in a photo. On
// renders of a head with a known camera, the default landmarker's 468 points must place it
// within a fixed distance of the truth, and closer than its 68 points do (whose jaw follows
// the outline of a turned head).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/avatar/avatar_builder.h"
#include "core/database/head_database.h"
#include "core/landmarks/face_view.h"
#include "core/landmarks/landmarker.h"
#include "core/model/face_model.h"
#include "tools/eval/synthetic_head_turn.h"

namespace headcast {
namespace {

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

// Mean image distance (px) between where two cameras put every 8th vertex of the face.
double face_displacement_px(const Camera& a, const Camera& b, const std::vector<float>& x) {
  const GeometryRange& face = model().geometries()[kFace];
  double sum = 0;
  int n = 0;
  for (int v = face.v_first; v <= face.v_last; v += 8) {
    const Eigen::Vector3d p(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
    sum += (a.project(p) - b.project(p)).norm();
    ++n;
  }
  return sum / n;
}

TEST(TextureCamera, DensePointsPlaceTheHeadOnThePhoto) {
  const std::unique_ptr<LandmarkDetector> detector = make_landmark_detector(Landmarker::kHybrid);
  const SubjectSetup setup;  // an ICT head not in any database, 640x480, fx = width
  const SyntheticSubject subject(model(), setup);
  const std::vector<float> head =
      sample_database_heads(model(), 1, setup.identity_seed)[0].vertices;
  const PoseIntrinsics intrinsics =
      PoseIntrinsics::for_image({setup.width, setup.height}, subject.focal_px());
  double dense_sum = 0, sparse_sum = 0;
  const double yaws[] = {0, -30, 30};
  for (double yaw : yaws) {
    const HeadRender r = subject.render({yaw, 0, 0});
    const std::vector<FaceLandmarks> faces = detector->detect(r.image);
    ASSERT_EQ(faces.size(), 1u) << "yaw " << yaw;
    ASSERT_EQ(faces[0].mesh468.size(), 468u);
    FaceView view = FaceView::of_points(r.image, faces[0].points, intrinsics);
    const TextureView sparse = texture_view(view, head, model());  // no dense points: the 68
    view.landmarks.mesh468 = faces[0].mesh468;
    const TextureView dense = texture_view(view, head, model());
    const double d = face_displacement_px(dense.camera, r.camera, head);
    const double s = face_displacement_px(sparse.camera, r.camera, head);
    std::printf("yaw %.0f: dense %.2f px, 68 points %.2f px\n", yaw, d, s);
    dense_sum += d;
    sparse_sum += s;
    // The head is ~180 px tall; a pixel here is a texel smear of ~2 mm on the face.
    EXPECT_LT(d, 3.0) << "yaw " << yaw << ": dense camera off the truth by " << d
                      << " px (68 points: " << s << ")";
  }
  EXPECT_LT(dense_sum / 3, 2.0) << "mean over the three views";
  EXPECT_LT(dense_sum, 0.8 * sparse_sum)
      << "dense " << dense_sum / 3 << " px, 68 points " << sparse_sum / 3 << " px on average";
}

}  // namespace
}  // namespace headcast
