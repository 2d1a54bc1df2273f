// Probe: can the focal length be told from three views (frontal, +-30 degrees) of a head?
// Renders n in-model heads (tuning seed 555) with a lens focal_scale times the image width
// (0.7 ... 3.0, the head moved back so it keeps its size), fits each head's views for an
// assumed focal 0.5 ... 4 times the width, and prints the fit's rms residual, the 68-point
// PnP residual and the side view's yaw for each assumption. docs/EVALUATION.md ("Focal
// length") has what it showed: the residual's minimum barely follows the true focal length
// and the side view's yaw hardly depends on it, so the daemon takes --focal from the
// configuration rather than estimating it.
//
//   build/focal_probe [n=4] [landmarker=hybrid] [robust]   (third argument: robust-fit)
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/fitting/landmark_fit.h"
#include "core/landmarks/dense_head_pose.h"
#include "core/landmarks/landmarker.h"
#include "core/model/face_model.h"
#include "core/shape/shape_methods.h"
#include "tools/eval/eval_scenes.h"

using namespace headcast;

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 4;
  const FaceModel model = FaceModel::load_default();
  auto detector =
      make_landmark_detector(argc > 2 ? parse_landmarker(argv[2]) : Landmarker::kHybrid);
  const auto subjects = eval::in_model_subjects(model, *detector, n, 555);
  const LandmarkFitter fitter = make_landmark_fitter(model);
  const LandmarkModelPoints neutral = LandmarkModelPoints::from_model(model);
  const LandmarkFitParams dense = ShapeMethodParams::dense_fit_params();
  const LandmarkFitParams robust = ShapeMethodParams::robust_fit_params();
  for (double scale : {0.7, 1.0, 1.5, 2.0, 3.0}) {
    for (const auto& s : subjects) {
      std::vector<FaceView> views;
      std::vector<double> true_yaw;
      for (double yaw : {0.0, -30.0, 30.0}) {
        const eval::EvalFrame f = s.render({yaw, 0, 0}, {}, scale);
        const auto faces = detector->detect(f.image);
        if (faces.empty()) continue;
        FaceView v;
        v.image = f.image;
        v.landmarks = faces[0];
        views.push_back(v);
        true_yaw.push_back(yaw);
      }
      std::printf("scale %.1f %s:", scale, s.name.c_str());
      double best_f = 0, best = 1e9;
      for (double fs = 0.5; fs <= 4.01; fs *= 1.189) {
        std::vector<FaceView> vv = views;
        for (auto& v : vv)
          v.intrinsics = PoseIntrinsics::for_image(v.image.size(), fs * v.image.cols);
        const LandmarkFitResult r = fitter.fit(vv, argc > 3 ? robust : dense);
        double pnp = 0;
        for (auto& v : vv)
          pnp += estimate_face_pose(v.landmarks, neutral, v.intrinsics).rms_reprojection_px;
        std::printf(" %.2f:%.3f/%.2f(%.0f)", fs, r.rms_px, pnp / vv.size(),
                    r.poses.size() > 1 ? r.poses[1].yaw_deg : 0);
        if (r.rms_px < best) best = r.rms_px, best_f = fs;
      }
      std::printf("  -> best %.2f\n", best_f);
    }
  }
}
