// A smile and an open mouth in the views must not leak into the head's identity (issue 10):
// the fit solves each view's expression along with the identity, and the GLB stays neutral.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/database/head_database.h"
#include "core/fitting/landmark_fit.h"
#include "core/landmarks/mesh_ict_correspondence.h"
#include "core/model/face_model.h"
#include "core/render/head_render.h"
#include "core/shape/shape_methods.h"
#include "tests/core/shape/exact_views.h"
#include "tests/core/shape/face_distance.h"

namespace headcast {
namespace {

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_TEST_DATA_DIR) + "/ict");
  return m;
}

std::vector<float> with_expression(std::vector<float> x,
                                   const std::vector<std::pair<std::string, float>>& named) {
  std::vector<float> w(model().num_expressions(), 0.f);
  for (const auto& [name, value] : named)
    for (int j = 0; j < model().num_expressions(); ++j)
      if (model().expression_names()[j] == name) w[j] = value;
  model().add_expression(w, x);
  return x;
}

std::vector<FaceView> views_of(const std::vector<float>& shape,
                               const MeshIctCorrespondence& table) {
  return testing::exact_views(model(), shape, visible_surface_mask(model()), &table);
}

using testing::mean_face_distance_mm;

int expression_index(const std::string& name) {
  for (int j = 0; j < model().num_expressions(); ++j)
    if (model().expression_names()[j] == name) return j;
  return -1;
}

struct Leak {
  double identity_mm = 0;          // mean over the heads
  double jaw_open = 0, smile = 0;  // the smiling views' solved weights, mean
  double neutral_max = 0;          // the largest weight solved in a neutral view
};

Leak leak_of(const ShapeMethods& methods, ShapeMethod method, const MeshIctCorrespondence& table) {
  Leak out;
  const auto heads = sample_database_heads(model(), 3, 4711);
  int n = 0;
  for (const auto& head : heads) {
    const std::vector<float> smiling = with_expression(
        head.vertices, {{"mouthSmile_L", 0.7f}, {"mouthSmile_R", 0.7f}, {"jawOpen", 0.5f}});
    const MethodShape neutral_fit = methods.reconstruct(method, views_of(head.vertices, table));
    const MethodShape smiling_fit = methods.reconstruct(method, views_of(smiling, table));
    out.identity_mm +=
        mean_face_distance_mm(neutral_fit.vertices, smiling_fit.vertices) / heads.size();
    if (!smiling_fit.fit || smiling_fit.fit->expressions.empty()) continue;
    for (const auto& w : smiling_fit.fit->expressions) {
      out.jaw_open += w[expression_index("jawOpen")];
      out.smile +=
          0.5 * (w[expression_index("mouthSmile_L")] + w[expression_index("mouthSmile_R")]);
      ++n;
    }
    for (const auto& w : neutral_fit.fit->expressions)
      for (float x : w) out.neutral_max = std::max(out.neutral_max, double(x));
  }
  if (n) out.jaw_open /= n, out.smile /= n;
  return out;
}

// Three held-out heads seen at 0 and +-30 degrees with their exact points, neutral and
// smiling (mouthSmile 0.7) with the jaw open (0.5); the product's fit parameters. Measured
// 2026-12-24: robust-fit 0.268 mm, dense-fit 0.259 mm; without the expression solve 1.33 and
// 1.62 mm.
TEST(ExpressionLeak, ASmileWithTheMouthOpenKeepsTheIdentity) {
  const MeshIctCorrespondence table = MeshIctCorrespondence::load(
      std::string(HEADCAST_TEST_DATA_DIR) + "/mediapipe/ict_correspondence.txt");
  LandmarkFitter fitter(model());
  fitter.use_dense_points(table);
  const ShapeMethods methods(fitter);  // the product's parameters
  ShapeMethodParams off;
  off.robust.expression_prior_sd = off.dense.expression_prior_sd = 0;
  const ShapeMethods without(fitter, off);
  for (const ShapeMethod method : {ShapeMethod::kRobustFit, ShapeMethod::kDenseFit}) {
    SCOPED_TRACE(shape_method_name(method));
    const Leak with = leak_of(methods, method, table);
    const Leak plain = leak_of(without, method, table);
    std::printf(
        "%s: identity from the smiling views %.3f mm from the neutral views' (%.3f mm "
        "without the expression solve); solved jawOpen %.2f, smile %.2f; largest weight "
        "in a neutral view %.2f\n",
        shape_method_name(method), with.identity_mm, plain.identity_mm, with.jaw_open, with.smile,
        with.neutral_max);
    EXPECT_LT(with.identity_mm, 0.3);
    EXPECT_GT(plain.identity_mm, 1.0) << "the test's smile is big enough to leak";
    EXPECT_GT(with.jaw_open, 0.3);
    EXPECT_GT(with.smile, 0.4);
    EXPECT_LT(with.neutral_max, 0.3) << "a neutral face reads as (nearly) no expression";
  }
}

}  // namespace
}  // namespace headcast
