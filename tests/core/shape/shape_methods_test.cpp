// The shape methods behind `headcast reconstruct --method`: names, and that each method
// does what it claims on held-out heads seen from the front and at +-30 degrees with
// exact landmarks (the full comparison, with detected landmarks and out-of-model heads,
// is tools/headcast_eval: docs/EVALUATION.md).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "core/common/error.h"
#include "core/database/head_database.h"
#include "core/database/head_sampler.h"
#include "core/landmarks/mesh_ict_correspondence.h"
#include "core/model/face_model.h"
#include "core/render/head_render.h"
#include "core/shape/shape_methods.h"
#include "tests/core/shape/exact_views.h"
#include "tools/eval/closest_point.h"
#include "tools/eval/shape_error.h"

namespace headcast {
namespace {

TEST(ShapeMethods, NamesRoundTripAndUnknownNamesAreRejected) {
  for (const std::string& name : shape_method_names())
    EXPECT_EQ(shape_method_name(parse_shape_method(name)), name);
  EXPECT_EQ(shape_method_names().size(), 7u);
  EXPECT_STREQ(shape_method_name(kDefaultShapeMethod), "robust-fit");
  try {
    parse_shape_method("best");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'best'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("regions-fit"), std::string::npos) << e.what();
  }
}

TEST(ShapeMethods, WithoutADatabaseOnlyTheFitsRun) {
  const FaceModel model = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  const LandmarkFitter fitter(model);
  const ShapeMethods methods(fitter);
  HeadRenderSetup s;
  const HeadRender r = render_head(model, model.neutral(), s, visible_surface_mask(model));
  const std::vector<FaceView> views{FaceView::of_points(
      r.image, r.landmarks, {r.camera.fx, r.camera.fy, r.camera.cx, r.camera.cy})};
  for (const std::string& name : shape_method_names()) {
    const ShapeMethod m = parse_shape_method(name);
    if (shape_method_needs_database(m)) {
      EXPECT_THROW(methods.reconstruct(m, views), Error) << name;
    } else {
      EXPECT_EQ(methods.reconstruct(m, views).vertices.size(), model.neutral().size()) << name;
    }
  }
  EXPECT_FALSE(shape_method_needs_database(kDefaultShapeMethod));
}

TEST(ShapeMethods, SideViewsMakeTheFitsBetterThanTheirSingleViewInputs) {
  const FaceModel model = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  const HeadDatabase db = HeadDatabase::build(model, sample_database_heads(model, 60, 20190217));
  const ShapeReconstructor reconstructor(model, db);
  const LandmarkFitter fitter(model);
  const ShapeMethods methods(reconstructor, fitter);
  const std::vector<uint8_t> mask = visible_surface_mask(model);
  EXPECT_THROW(methods.reconstruct(ShapeMethod::kFit, {}), Error);

  double err[5] = {0, 0, 0, 0, 0}, err_regions_frontal_fit = 0;
  const auto heads = sample_database_heads(model, 4, 31337);  // not database heads
  for (const auto& head : heads) {
    const std::vector<FaceView> views = testing::exact_views(model, head.vertices, mask);
    for (ShapeMethod m : {ShapeMethod::kMean, ShapeMethod::kRegions, ShapeMethod::kFit,
                          ShapeMethod::kRegionsFit, ShapeMethod::kRobustFit}) {
      const MethodShape out = methods.reconstruct(m, views);
      ASSERT_EQ(out.vertices.size(), head.vertices.size());
      EXPECT_EQ(out.regions.has_value(),
                m == ShapeMethod::kRegions || m == ShapeMethod::kRegionsFit);
      EXPECT_EQ(out.fit.has_value(), m != ShapeMethod::kMean && m != ShapeMethod::kRegions);
      if (out.fit) {
        EXPECT_EQ(out.fit->poses.size(), 3u);
      }
      err[static_cast<int>(m)] +=
          face_error_mm(reconstructor.regions(), out.vertices, head.vertices) / heads.size();
    }
    err_regions_frontal_fit +=
        face_error_mm(reconstructor.regions(),
                      methods.reconstruct(ShapeMethod::kRegionsFit, {views[0]}).vertices,
                      head.vertices) /
        heads.size();
  }
  std::printf(
      "face error over %zu held-out heads, exact landmarks: mean %.2f, regions %.2f, fit %.2f, "
      "regions-fit "
      "%.2f, robust-fit %.2f mm (regions-fit on the frontal view only %.2f mm)\n",
      heads.size(), err[0], err[1], err[2], err[3], err[4], err_regions_frontal_fit);
  EXPECT_LT(err[1], err[0]);                   // the paper's method beats the mean head
  EXPECT_LT(err[2], err[0]);                   // so does the fit
  EXPECT_LT(err[3], err[1]);                   // the fit adds to the regions
  EXPECT_LT(err[3], err_regions_frontal_fit);  // and the side views add to the fit
  EXPECT_LT(err[4], err[0]);
}

// The face's surface error as NoW measures it, in mm: the fitted face's vertices (the narrow
// face area within 9 cm of the nose tip, iBUG 31), aligned to the truth's by a similarity of
// their vertices, and each one's distance to the truth's face surface. Points in images tell
// the face's shape, not where the head sits in the model's frame, nor its size (a larger
// head further away looks the same), nor how the model's vertices slide along the surface.
double surface_error_mm(const FaceModel& model, const std::vector<float>& shape,
                        const std::vector<float>& truth) {
  constexpr int kNarrowFaceLast = 6705;
  const int tip = model.landmark_vertices()[30];
  auto at = [](const std::vector<float>& x, int v) {
    return Eigen::Vector3d(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
  };
  std::vector<int> face;
  for (int v = 0; v <= kNarrowFaceLast; ++v)
    if ((at(truth, v) - at(truth, tip)).norm() < 9.0) face.push_back(v);
  Eigen::Matrix3Xd a(3, face.size()), b(3, face.size());
  for (size_t k = 0; k < face.size(); ++k) {
    a.col(k) = at(shape, face[k]);
    b.col(k) = at(truth, face[k]);
  }
  const Eigen::Matrix4d t = Eigen::umeyama(a, b, true);
  eval::TriangleMesh surface;
  for (int v = 0; v < model.num_vertices(); ++v) surface.vertices.push_back(at(truth, v));
  for (int f = 0; f < model.num_triangles(); ++f) {
    const int* c = &model.triangles()[3 * f];
    if (c[0] <= kNarrowFaceLast && c[1] <= kNarrowFaceLast && c[2] <= kNarrowFaceLast)
      surface.triangles.push_back({c[0], c[1], c[2]});
  }
  const eval::ClosestPointTree tree(surface);
  double sum = 0;
  for (size_t k = 0; k < face.size(); ++k)
    sum += std::sqrt(
        tree.closest(t.topLeftCorner<3, 3>() * a.col(k) + t.topRightCorner<3, 1>()).distance_sq);
  return 10 * sum / face.size();
}

// dense-fit with the 468 points where the table puts them (exact projections, as a perfect
// mesh landmarker would give), both fits told the points are exact: seven times the
// evidence of the 68 exact points, so a much closer head. Measured 2026-12-24 on these 4 heads: see
// the printout. A table read with the wrong weights or vertices, or a dense basis built from the
// wrong rows, loses that.
TEST(ShapeMethods, DenseFitOnExactMeshPointsBeatsTheSixtyEight) {
  const FaceModel model = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  LandmarkFitter fitter(model);
  const MeshIctCorrespondence table = MeshIctCorrespondence::load(
      std::string(HEADCAST_TEST_DATA_DIR) + "/mediapipe/ict_correspondence.txt");
  fitter.use_dense_points(table);
  ASSERT_TRUE(fitter.has_dense_points());
  // Exact points: both fits told so (2 % of the eye distance, not the detectors' 10 %).
  ShapeMethodParams params;
  params.robust.sigma_iod = 0.02;
  params.dense = params.robust;
  params.dense.dense_sigma_iod = 0.02;
  const ShapeMethods methods(fitter, params);
  const std::vector<uint8_t> mask = visible_surface_mask(model);
  double robust = 0, dense = 0, sparse_only = 0;
  const auto heads = sample_database_heads(model, 4, 31337);
  for (const auto& head : heads) {
    std::vector<FaceView> views = testing::exact_views(model, head.vertices, mask, &table);
    const MethodShape d = methods.reconstruct(ShapeMethod::kDenseFit, views);
    ASSERT_TRUE(d.fit.has_value());
    EXPECT_EQ(d.fit->poses.size(), 3u);
    dense += surface_error_mm(model, d.vertices, head.vertices) / heads.size();
    robust += surface_error_mm(model, methods.reconstruct(ShapeMethod::kRobustFit, views).vertices,
                               head.vertices) /
              heads.size();
    // Without the 468 points dense-fit is robust-fit.
    for (FaceView& v : views) v.landmarks.mesh468.clear();
    sparse_only +=
        surface_error_mm(model, methods.reconstruct(ShapeMethod::kDenseFit, views).vertices,
                         head.vertices) /
        heads.size();
  }
  std::printf(
      "surface error over %zu held-out heads, exact points: robust-fit (68) %.4f, dense-fit (468) "
      "%.4f mm, "
      "dense-fit without the 468 %.4f mm\n",
      heads.size(), robust, dense, sparse_only);
  EXPECT_LT(dense, 0.6 * robust);
  EXPECT_NEAR(sparse_only, robust, 1e-9);
}

}  // namespace
}  // namespace headcast
