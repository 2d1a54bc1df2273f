// Issue 10's expression test on textured heads, for the method that reads the photos:
// photo-fit. tests/core/shape/expression_leak_test.cpp renders untextured grey heads, where
// a photometric term sees only shading; here three of the evaluation's in-model heads
// (tools/eval/eval_scenes.h: skin from photos, each view under its own lights) are seen in
// the evaluation's frontal and +-30 degree stills, neutral and smiling (mouthSmile 0.7) with
// the jaw open (0.5), with their exact landmarks so that detector error does not mix in.
//
// photo-fit does not meet the 0.3 mm (that is one reason it is not the default;
// docs/EVALUATION.md): measured 2026-12-25, 0.59 mm, from 1.41 mm before each view's camera
// was placed with its expression and the moved surface left out of the photo term
// (robust-fit 0.38 mm on these heads, 0.27 mm on the grey test's). The test holds what was
// gained: the two measures must at least halve the leak, and it must stay under 0.75 mm.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "core/fitting/landmark_fit.h"
#include "core/landmarks/face_view.h"
#include "core/landmarks/landmark_detector.h"
#include "core/model/face_model.h"
#include "core/shape/shape_methods.h"
#include "tests/core/shape/face_distance.h"
#include "tools/eval/eval_scenes.h"

namespace headcast::eval {
namespace {

std::vector<FaceView> exact_stills(const EvalSubject& subject) {
  std::vector<FaceView> views;
  for (const EvalStill& still : standard_views(subject)) {
    const EvalFrame& f = still.frame;
    views.push_back(FaceView::of_points(f.image, f.landmarks, f.intrinsics));
    views.back().landmarks.jaw_follows_outline = false;  // fixed vertices, not the outline
  }
  return views;
}

TEST(TexturedExpressionLeak, ASmileWithTheMouthOpenKeepsThePhotoFitIdentity) {
  const FaceModel model = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  const auto detector = make_dlib_landmark_detector();  // places the photos' skin on the heads
  std::vector<EvalSubject> subjects = in_model_subjects(model, *detector, 3, 4711);
  LandmarkFitter fitter(model);
  const ShapeMethods methods(fitter);  // the product's parameters
  ShapeMethodParams plain_params;
  plain_params.photo.expression_moved_cm = 0;
  plain_params.photo_cameras_with_expression = false;
  const ShapeMethods plain(fitter, plain_params);
  double leak = 0, leak_plain = 0, leak_robust = 0;
  for (EvalSubject& s : subjects) {
    const std::vector<FaceView> neutral = exact_stills(s);
    add_open_smile(model, s.mesh.vertices_cm);
    const std::vector<FaceView> smiling = exact_stills(s);
    auto between = [&](const ShapeMethods& m, ShapeMethod method) {
      return testing::mean_face_distance_mm(m.reconstruct(method, neutral).vertices,
                                            m.reconstruct(method, smiling).vertices);
    };
    const double d = between(methods, ShapeMethod::kPhotoFit);
    const double d_plain = between(plain, ShapeMethod::kPhotoFit);
    const double d_robust = between(methods, ShapeMethod::kRobustFit);
    std::printf(
        "%s: photo-fit %.3f mm (without the expression's cameras and mask %.3f), robust-fit %.3f\n",
        s.name.c_str(), d, d_plain, d_robust);
    leak += d / subjects.size();
    leak_plain += d_plain / subjects.size();
    leak_robust += d_robust / subjects.size();
  }
  std::printf(
      "mean: photo-fit %.3f mm, without the expression's cameras and mask %.3f, robust-fit %.3f\n",
      leak, leak_plain, leak_robust);
  EXPECT_LT(leak, 0.5 * leak_plain)
      << "the expression's cameras and mask keep most of the smile out";
  EXPECT_LT(leak, 0.75);
}

}  // namespace
}  // namespace headcast::eval
