// Compares shape reconstruction methods on held-out heads (in-model: ICT identities with
// another seed than the database), with exact landmark projections plus 1 px noise:
// mean head, the paper's regions, a landmark fit (1 and 3 views), and regions + fit.
//   method_eval [--queries N]
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "core/database/head_database.h"
#include "core/evaluation/shape_error.h"
#include "core/fitting/landmark_fit.h"
#include "core/model/face_model.h"
#include "core/shape/shape_reconstructor.h"

using namespace headcast;

int main(int argc, char** argv) {
  int n = 24;
  for (int i = 1; i + 1 < argc; ++i)
    if (!std::strcmp(argv[i], "--queries")) n = std::atoi(argv[++i]);
  const FaceModel model = FaceModel::load_default();
  const HeadDatabase db = HeadDatabase::build(model, sample_database_heads(model, 217, 20190217));
  const ShapeReconstructor rec(model, db);
  const LandmarkFitter fitter(model);
  const auto mask = visible_surface_mask(model);
  const auto mean = db.mean_head();
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.f, 1.f);
  const char* names[] = {"mean", "regions", "fit (frontal)", "fit (3 views)", "regions+fit (frontal)",
                         "regions+fit (3 views)"};
  double err[6] = {0, 0, 0, 0, 0, 0};
  for (auto& head : sample_database_heads(model, n, 777)) {
    std::vector<FitView> views;
    HeadRender frontal;
    for (double yaw : {0.0, -30.0, 30.0}) {
      HeadRenderSetup s;
      s.width = 640;
      s.height = 480;
      s.horizontal_fov_deg = 50;
      s.distance_cm = 55;
      s.rotation.yaw_deg = yaw;
      HeadRender r = render_head(model, head.vertices, s, mask);
      for (auto& p : r.landmarks) p += cv::Point2f(noise(rng), noise(rng));
      views.push_back({r.landmarks, {r.camera.fx, r.camera.fy, r.camera.cx, r.camera.cy}});
      if (yaw == 0.0) frontal = r;
    }
    const ShapeResult regions = rec.reconstruct(frontal.image, frontal.landmarks, views[0].intrinsics);
    LandmarkFitParams fp;
    const auto fit1 = fitter.fit({views[0]}, fp);
    const auto fit3 = fitter.fit(views, fp);
    const Eigen::VectorXd c_reg = fitter.project_shape(regions.vertices);
    const auto rf1 = fitter.fit({views[0]}, fp, c_reg);
    const auto rf3 = fitter.fit(views, fp, c_reg);
    const std::vector<float>* outs[6];
    const auto s_fit1 = fitter.shape(fit1.coeffs), s_fit3 = fitter.shape(fit3.coeffs);
    const auto s_rf1 = fitter.add_identity(regions.vertices, rf1.coeffs - c_reg);
    const auto s_rf3 = fitter.add_identity(regions.vertices, rf3.coeffs - c_reg);
    outs[0] = &mean;
    outs[1] = &regions.vertices;
    outs[2] = &s_fit1;
    outs[3] = &s_fit3;
    outs[4] = &s_rf1;
    outs[5] = &s_rf3;
    for (int m = 0; m < 6; ++m) err[m] += face_error_mm(rec.regions(), *outs[m], head.vertices);
  }
  for (int m = 0; m < 6; ++m) std::printf("| %s | %.3f |\n", names[m], err[m] / n);
  return 0;
}
