#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Geometry>

#include "core/common/error.h"
#include "core/render/head_render.h"
#include "core/model/face_model.h"
#include "tests/tools/eval/now_test_meshes.h"
#include "tools/eval/now_error.h"
#include "tools/eval/now_ict.h"

namespace headcast::eval {
namespace {

using Eigen::Vector3d;

std::vector<Vector3d> transformed(const std::vector<Vector3d>& points, const Similarity& s) {
  std::vector<Vector3d> out;
  for (const Vector3d& p : points) out.push_back(s.apply(p));
  return out;
}

Similarity make_similarity(double scale, const Vector3d& axis, double angle, const Vector3d& t) {
  Similarity s;
  s.scale = scale;
  s.rotation = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  s.translation = t;
  return s;
}

double max_of(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

double rms(const std::vector<double>& v) {
  double sum = 0;
  for (double d : v) sum += d * d;
  return std::sqrt(sum / static_cast<double>(v.size()));
}

// A head-sized ellipsoid (three different radii, so no rotation slides it onto itself)
// scanned on its front (z > 0) half, with 7 landmark vertices spread over that half.
struct NowErrorEllipsoid : ::testing::Test {
  void SetUp() override {
    mesh = test::ellipsoid({75, 95, 60}, 60, 80);
    std::mt19937 rng(3);
    for (const Vector3d& p : test::sample_surface(mesh, 4000, rng)) {
      if (p.z() > 0) scan.push_back(p);
    }
    for (int v : {130, 300, 450, 700, 900, 1210, 1500}) landmarks.push_back(mesh.vertices[v]);
  }
  TriangleMesh mesh;
  std::vector<Vector3d> scan, landmarks;
};

TEST_F(NowErrorEllipsoid, IdenticalSurfacesGiveZero) {
  ASSERT_GT(scan.size(), 1500u);
  const NowShapeError e = now_shape_error(mesh, landmarks, scan, landmarks);
  EXPECT_EQ(e.count, static_cast<int>(scan.size()));
  EXPECT_EQ(e.distances_mm.size(), scan.size());
  EXPECT_LT(max_of(e.distances_mm), 1e-6);
  EXPECT_LT(e.median_mm, 1e-6);
  EXPECT_LT(e.std_mm, 1e-6);
  EXPECT_NEAR(e.predicted_to_scan.scale, 1, 1e-9);
}

// The prediction in centimetres, turned and moved: the landmark similarity finds the
// transform and the error stays at zero.
TEST_F(NowErrorEllipsoid, UndoesAKnownSimilarity) {
  const Similarity to_cm = make_similarity(0.1, {1, 2, -1}, 0.7, {3, -20, 45});
  TriangleMesh predicted = mesh;
  predicted.vertices = transformed(mesh.vertices, to_cm);
  const NowShapeError e =
      now_shape_error(predicted, transformed(landmarks, to_cm), scan, landmarks);
  EXPECT_LT(max_of(e.distances_mm), 1e-6);
  EXPECT_NEAR(e.landmark_alignment.scale, 10, 1e-9);
  EXPECT_LT((e.predicted_to_scan.rotation - to_cm.rotation.transpose()).norm(), 1e-9);
  // The reported transform maps the prediction onto the scan surface.
  for (int v : {0, 500, 2000}) {
    EXPECT_LT((e.predicted_to_scan.apply(predicted.vertices[v]) - mesh.vertices[v]).norm(), 1e-6);
  }
}

// Scan landmarks misplaced together (turned by 2 degrees and moved by 4 mm): the landmark
// similarity alone leaves millimetres of error, ICP removes it.
TEST_F(NowErrorEllipsoid, IcpUndoesLandmarkMisalignment) {
  const Similarity off = make_similarity(1, {1, -1, 0.5}, std::acos(-1.0) / 90, {3, -2, 2});
  NowOptions landmarks_only;
  landmarks_only.max_icp_iterations = 0;
  const std::vector<Vector3d> moved = transformed(landmarks, off);
  const NowShapeError before = now_shape_error(mesh, landmarks, scan, moved, landmarks_only);
  const NowShapeError after = now_shape_error(mesh, landmarks, scan, moved);
  EXPECT_EQ(before.icp_iterations, 0);
  EXPECT_DOUBLE_EQ(before.mean_mm, before.landmark_mean_mm);
  EXPECT_NEAR(after.landmark_mean_mm, before.mean_mm, 1e-12);
  EXPECT_GT(before.mean_mm, 1.0);
  EXPECT_LT(after.mean_mm, 1e-3);
  EXPECT_LT(max_of(after.distances_mm), 1e-2);
  EXPECT_TRUE(after.converged);
  std::printf("landmark-only mean %.3f mm -> ICP mean %.6f mm (%d iterations)\n", before.mean_mm,
              after.mean_mm, after.icp_iterations);
}

// Independent landmark noise also gets the scale wrong, which rigid ICP cannot undo (and
// should not: the scale is the landmarks' call in this protocol); with the scale freed,
// as in NoW's own refinement, ICP fits the surface again.
TEST_F(NowErrorEllipsoid, RandomLandmarkNoiseLeavesOnlyTheScaleError) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 3);
  std::vector<Vector3d> noisy = landmarks;
  for (Vector3d& l : noisy) l += Vector3d(noise(rng), noise(rng), noise(rng));
  const NowShapeError rigid = now_shape_error(mesh, landmarks, scan, noisy);
  NowOptions free_scale;
  free_scale.refine_scale = true;
  const NowShapeError scaled = now_shape_error(mesh, landmarks, scan, noisy, free_scale);
  const double scale_error = std::abs(rigid.predicted_to_scan.scale - 1);
  EXPECT_GT(scale_error, 1e-3);
  EXPECT_LT(rigid.mean_mm, rigid.landmark_mean_mm);
  // What is left is about the scale error times the size of the ellipsoid (60-95 mm).
  EXPECT_LT(rigid.mean_mm, 100 * scale_error);
  EXPECT_LT(scaled.mean_mm, 1e-2);
  EXPECT_NEAR(scaled.predicted_to_scan.scale, 1, 1e-4);
  std::printf(
      "noisy landmarks: landmark-only %.3f mm, rigid ICP %.3f mm (scale %.4f), "
      "free-scale ICP %.5f mm\n",
      rigid.landmark_mean_mm, rigid.mean_mm, rigid.predicted_to_scan.scale, scaled.mean_mm);
}

// The prediction is the scanned cube grown by 2 mm on every side; the scan a regular
// grid on the middle of each face, the same on all six (away from the edges, where a turn
// would bring a face nearer some points; and balanced, or the least-squares fit would
// move towards the side with more points). With the landmarks matching, any rigid motion
// brings some faces nearer and others farther, so ICP stays and every scan point is
// exactly 2 mm from the prediction.
TEST(NowErrorOffset, GrownCubeIsTwoMillimetresAway) {
  const double h = 40;
  const TriangleMesh predicted = test::cube(h + 2, 8);
  std::vector<Vector3d> scan;
  const int k = 20;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      for (int i = 0; i < k; ++i) {
        for (int j = 0; j < k; ++j) {
          Vector3d p;
          p[axis] = sign * h;
          p[(axis + 1) % 3] = -h / 2 + h * (i + 0.5) / k;
          p[(axis + 2) % 3] = -h / 2 + h * (j + 0.5) / k;
          scan.push_back(p);
        }
      }
    }
  }
  const std::vector<Vector3d> landmarks = {{-20, 15, 30}, {-5, 15, 30}, {5, 15, 30},
                                           {20, 15, 30},  {0, 0, 40},   {-12, -15, 30},
                                           {12, -15, 30}};
  const NowShapeError e = now_shape_error(predicted, landmarks, scan, landmarks);
  EXPECT_NEAR(e.mean_mm, 2, 1e-9);
  EXPECT_NEAR(e.median_mm, 2, 1e-9);
  EXPECT_LT(e.std_mm, 1e-9);
  EXPECT_TRUE(e.converged);
  // NoW's own refinement also frees the scale, and then the grown cube shrinks onto the
  // scan: the difference the header documents.
  NowOptions free_scale;
  free_scale.refine_scale = true;
  free_scale.max_icp_iterations = 100;
  const NowShapeError shrunk = now_shape_error(predicted, landmarks, scan, landmarks, free_scale);
  EXPECT_LT(shrunk.mean_mm, 0.05);
  EXPECT_NEAR(shrunk.predicted_to_scan.scale, h / (h + 2), 1e-3);
}

TEST(NowErrorInput, BadInputThrows) {
  const TriangleMesh mesh = test::cube(10, 2);
  const std::vector<Vector3d> scan = {{10, 0, 0}, {0, 10, 0}};
  const std::vector<Vector3d> lm = {{10, 0, 0}, {0, 10, 0}, {0, 0, 10}, {-10, 0, 0}};
  EXPECT_NO_THROW(now_shape_error(mesh, lm, scan, lm));
  EXPECT_THROW(now_shape_error(mesh, lm, {}, lm), Error);
  const std::vector<Vector3d> two(lm.begin(), lm.begin() + 2);
  EXPECT_THROW(now_shape_error(mesh, two, scan, two), Error);
  const std::vector<Vector3d> collinear = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {5, 5, 5}};
  EXPECT_THROW(now_shape_error(mesh, collinear, scan, lm), Error);
  EXPECT_THROW(now_shape_error(mesh, lm, scan, collinear), Error);
  const std::vector<Vector3d> same(4, Vector3d(1, 2, 3));
  EXPECT_THROW(now_shape_error(mesh, lm, scan, same), Error);
  const std::vector<Vector3d> three(lm.begin(), lm.begin() + 3);
  EXPECT_THROW(now_shape_error(mesh, lm, scan, three), Error);
  std::vector<Vector3d> nan_scan = scan;
  nan_scan[1].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(now_shape_error(mesh, lm, nan_scan, lm), Error);
  TriangleMesh bad = mesh;
  bad.triangles[3][1] = static_cast<int>(bad.vertices.size());
  EXPECT_THROW(now_shape_error(bad, lm, scan, lm), Error);
  TriangleMesh none = mesh;
  none.triangles.clear();
  EXPECT_THROW(now_shape_error(none, lm, scan, lm), Error);
  NowOptions negative;
  negative.max_icp_iterations = -1;
  EXPECT_THROW(now_shape_error(mesh, lm, scan, lm, negative), Error);
  EXPECT_THROW(now_face_crop(scan, lm), Error);  // needs the 7 NoW landmarks
}

TEST(NowErrorCrop, KeepsNoWsSphereAroundTheFaceCentre) {
  // Outer eye corners 100 mm apart, inner ones 30 mm, nose 50 mm below the bridge:
  // centre 15 mm above the nose, radius 1.4 * (100 + 50) / 2 = 105 mm.
  const std::vector<Vector3d> lm = {{-50, 0, 0},  {-15, 0, 0},   {15, 0, 0},  {50, 0, 0},
                                    {0, -50, 10}, {-25, -70, 0}, {25, -70, 0}};
  const Vector3d bridge(0, 0, 0), nose(0, -50, 10);
  const Vector3d centre = nose + 0.3 * (bridge - nose);
  const double radius = 1.4 * (100 + (bridge - nose).norm()) / 2;
  const Vector3d dir = Vector3d(1, 2, -2).normalized();
  const std::vector<Vector3d> points = {centre, centre + (radius - 0.01) * dir,
                                        centre + (radius + 0.01) * dir, centre - 200 * dir};
  const std::vector<Vector3d> kept = now_face_crop(points, lm);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0], points[0]);
  EXPECT_EQ(kept[1], points[1]);
}

TEST(NowErrorLandmarks, NowLandmarkNumbersAreTheIbugEyeNoseMouthPoints) {
  // 1-based iBUG-68: 37/46 outer eye corners, 40/43 inner, 31 nose tip, 49/55 mouth corners.
  EXPECT_EQ(kNowLandmarkIbug, (std::array<int, 7>{37, 40, 43, 46, 31, 49, 55}));
}

// The ICT head: visible skin as the prediction, the NoW crop of another identity's face
// vertices (in mm, moved and turned) as the scan.
struct NowErrorIct : ::testing::Test {
  static void SetUpTestSuite() { model = new FaceModel(FaceModel::load_default()); }
  static void TearDownTestSuite() { delete model; }
  static std::vector<Vector3d> face_scan(const std::vector<Vector3d>& vertices_mm) {
    std::vector<Vector3d> points;
    const GeometryRange& face = model->geometries()[kFace];
    for (int v = face.v_first; v <= face.v_last; ++v) points.push_back(vertices_mm[v]);
    return now_face_crop(points, now_landmark_points(*model, vertices_mm));
  }
  static FaceModel* model;
};
FaceModel* NowErrorIct::model = nullptr;

TEST_F(NowErrorIct, IctHelpersConvertToMillimetres) {
  const std::vector<float>& cm = model->neutral();
  const std::vector<Vector3d> mm = ict_vertices_mm(cm);
  ASSERT_EQ(mm.size(), static_cast<size_t>(model->num_vertices()));
  EXPECT_DOUBLE_EQ(mm[17].y(), 10.0 * cm[3 * 17 + 1]);
  const std::vector<uint8_t> mask = visible_surface_mask(*model);
  const TriangleMesh skin = ict_surface_mm(*model, cm, mask);
  EXPECT_EQ(skin.triangles.size(),
            static_cast<size_t>(std::count(mask.begin(), mask.end(), uint8_t{1})));
  EXPECT_EQ(ict_surface_mm(*model, cm).triangles.size(),
            static_cast<size_t>(model->num_triangles()));
  const std::vector<Vector3d> lm = now_landmark_points(*model, mm);
  ASSERT_EQ(lm.size(), 7u);
  EXPECT_EQ(lm[4], mm[model->landmark_vertices()[30]]);  // iBUG 31, the nose tip
  // The eye corners span a head's width: about 9 cm outer to outer.
  EXPECT_GT((lm[0] - lm[3]).norm(), 70);
  EXPECT_LT((lm[0] - lm[3]).norm(), 120);
  EXPECT_THROW(ict_vertices_mm(std::vector<float>(10)), Error);
  EXPECT_THROW(ict_surface_mm(*model, cm, std::vector<uint8_t>(3, 1)), Error);
  EXPECT_THROW(ict_surface_mm(*model, std::vector<float>(30)), Error);
}

TEST_F(NowErrorIct, SameHeadIsZero) {
  const std::vector<Vector3d> mm = ict_vertices_mm(model->neutral());
  const TriangleMesh skin = ict_surface_mm(*model, model->neutral(), visible_surface_mask(*model));
  const std::vector<Vector3d> scan = face_scan(mm);
  ASSERT_GT(scan.size(), 2000u);
  const std::vector<Vector3d> lm = now_landmark_points(*model, mm);
  const NowShapeError e = now_shape_error(skin, lm, scan, lm);
  EXPECT_LT(max_of(e.distances_mm), 1e-6);
}

// Another identity against the neutral: a clearly non-zero error that does not depend on
// where the scan sits or on the prediction's unit, and ICP lowers it below the
// landmark-only figure. Also the timing the caller relies on.
TEST_F(NowErrorIct, AnotherIdentityIsPoseInvariantAndExact) {
  std::vector<float> coeffs(model->num_identity_modes(), 0.f);
  for (int k = 0; k < 10; ++k) coeffs[k] = (k % 2 ? -1.5f : 1.5f);
  const std::vector<Vector3d> other = ict_vertices_mm(model->shape(coeffs));
  const std::vector<Vector3d> scan = face_scan(other);
  const std::vector<Vector3d> scan_lm = now_landmark_points(*model, other);
  const std::vector<Vector3d> mm = ict_vertices_mm(model->neutral());
  const TriangleMesh skin = ict_surface_mm(*model, model->neutral(), visible_surface_mask(*model));
  const std::vector<Vector3d> lm = now_landmark_points(*model, mm);

  const auto start = std::chrono::steady_clock::now();
  const NowShapeError e = now_shape_error(skin, lm, scan, scan_lm);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "ICT: %zu skin triangles, %d scan points: median %.3f mean %.3f std %.3f mm "
      "(landmarks only %.3f mm), %d ICP iterations%s, %.3f s\n",
      skin.triangles.size(), e.count, e.median_mm, e.mean_mm, e.std_mm, e.landmark_mean_mm,
      e.icp_iterations, e.converged ? " (converged)" : "", seconds);
  EXPECT_GT(e.mean_mm, 0.3);
  // ICP lowers the sum of squared distances (NoW's objective), not necessarily the mean.
  NowOptions landmarks_only;
  landmarks_only.max_icp_iterations = 0;
  const NowShapeError start_e = now_shape_error(skin, lm, scan, scan_lm, landmarks_only);
  EXPECT_LT(rms(e.distances_mm), rms(start_e.distances_mm));
  EXPECT_TRUE(e.converged);
  // The distances are the exact ones for the reported alignment (the candidate lists
  // ICP reuses change nothing) ...
  TriangleMesh aligned = skin;
  aligned.vertices = transformed(skin.vertices, e.predicted_to_scan);
  for (int j = 0; j < e.count; j += 97) {
    const double want = std::sqrt(closest_point_brute_force(aligned, scan[j]).distance_sq);
    ASSERT_NEAR(e.distances_mm[j], want, 1e-9) << "scan point " << j;
  }
  // ... and a local minimum of the sum of squares: small motions do not lower it.
  const ClosestPointTree aligned_tree(aligned);
  auto sum_sq_after = [&](const Similarity& motion) {
    double sum = 0;
    for (const Vector3d& q : scan) sum += aligned_tree.closest(motion.apply(q)).distance_sq;
    return sum;
  };
  const double at_minimum = sum_sq_after(Similarity{});
  for (const Vector3d& axis : {Vector3d(1, 0, 0), Vector3d(0, 1, 0), Vector3d(0, 0, 1)}) {
    for (double sign : {-1.0, 1.0}) {
      EXPECT_GT(sum_sq_after(make_similarity(1, axis, sign * 1e-3, Vector3d::Zero())),
                at_minimum * (1 - 1e-6));
      EXPECT_GT(sum_sq_after(make_similarity(1, axis, 0, sign * 0.05 * axis)),
                at_minimum * (1 - 1e-6));
    }
  }

  // Same scan turned and moved; prediction in centimetres, turned the other way.
  const Similarity move = make_similarity(1, {0.3, 1, 0.2}, 0.5, {40, -300, 620});
  const Similarity cm = make_similarity(0.1, {1, 0, 0.4}, -0.3, {2, 3, -4});
  TriangleMesh skin_cm = skin;
  skin_cm.vertices = transformed(skin.vertices, cm);
  const NowShapeError moved = now_shape_error(skin_cm, transformed(lm, cm), transformed(scan, move),
                                              transformed(scan_lm, move));
  EXPECT_NEAR(moved.mean_mm, e.mean_mm, 1e-3);
  EXPECT_NEAR(moved.median_mm, e.median_mm, 1e-3);
  EXPECT_NEAR(moved.std_mm, e.std_mm, 1e-3);
}

}  // namespace
}  // namespace headcast::eval
