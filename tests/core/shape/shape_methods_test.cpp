// The shape methods behind `headcast reconstruct --method`: names, and that each method
// does what it claims on held-out heads seen from the front and at +-30 degrees with
// exact landmarks (the full comparison, with detected landmarks and out-of-model heads,
// is tools/headcast_eval: docs/EVALUATION.md).
#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/database/head_database.h"
#include "core/render/head_render.h"
#include "core/database/head_sampler.h"
#include "tools/eval/shape_error.h"
#include "core/model/face_model.h"
#include "core/shape/shape_methods.h"

namespace headcast {
namespace {

TEST(ShapeMethods, NamesRoundTripAndUnknownNamesAreRejected) {
  for (const std::string& name : shape_method_names()) EXPECT_EQ(shape_method_name(parse_shape_method(name)), name);
  EXPECT_EQ(shape_method_names().size(), 5u);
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
  const std::vector<FaceView> views{
      FaceView::of_points(r.image, r.landmarks, {r.camera.fx, r.camera.fy, r.camera.cx, r.camera.cy})};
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
    std::vector<FaceView> views;
    for (double yaw : {0.0, -30.0, 30.0}) {
      HeadRenderSetup s;
      s.width = 640;
      s.height = 480;
      s.horizontal_fov_deg = 50;
      s.distance_cm = 55;
      s.rotation.yaw_deg = yaw;
      const HeadRender r = render_head(model, head.vertices, s, mask);
      views.push_back(FaceView::of_points(r.image, r.landmarks, {r.camera.fx, r.camera.fy, r.camera.cx, r.camera.cy}));
    }
    for (ShapeMethod m : {ShapeMethod::kMean, ShapeMethod::kRegions, ShapeMethod::kFit, ShapeMethod::kRegionsFit,
                          ShapeMethod::kRobustFit}) {
      const MethodShape out = methods.reconstruct(m, views);
      ASSERT_EQ(out.vertices.size(), head.vertices.size());
      EXPECT_EQ(out.regions.has_value(), m == ShapeMethod::kRegions || m == ShapeMethod::kRegionsFit);
      EXPECT_EQ(out.fit.has_value(), m != ShapeMethod::kMean && m != ShapeMethod::kRegions);
      if (out.fit) {
        EXPECT_EQ(out.fit->poses.size(), 3u);
      }
      err[static_cast<int>(m)] += face_error_mm(reconstructor.regions(), out.vertices, head.vertices) / heads.size();
    }
    err_regions_frontal_fit +=
        face_error_mm(reconstructor.regions(), methods.reconstruct(ShapeMethod::kRegionsFit, {views[0]}).vertices,
                      head.vertices) /
        heads.size();
  }
  std::printf("face error over %zu held-out heads, exact landmarks: mean %.2f, regions %.2f, fit %.2f, regions-fit "
              "%.2f, robust-fit %.2f mm (regions-fit on the frontal view only %.2f mm)\n",
              heads.size(), err[0], err[1], err[2], err[3], err[4], err_regions_frontal_fit);
  EXPECT_LT(err[1], err[0]);  // the paper's method beats the mean head
  EXPECT_LT(err[2], err[0]);  // so does the fit
  EXPECT_LT(err[3], err[1]);  // the fit adds to the regions
  EXPECT_LT(err[3], err_regions_frontal_fit);  // and the side views add to the fit
  EXPECT_LT(err[4], err[0]);
}

}  // namespace
}  // namespace headcast
