#include "tools/mouth_open_solve.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "core/common/error.h"
#include "core/expression/expression_solver.h"
#include "core/fitting/landmark_fit.h"
#include "core/landmarks/landmark_detector.h"
#include "core/model/face_model.h"
#include "core/shape/shape_methods.h"
#include "core/tracking/face_tracker.h"
#include "tools/mouth_open_clip.h"

namespace headcast {

int jaw_open_index(const FaceModel& model) {
  const auto& names = model.expression_names();
  const auto it = std::find(names.begin(), names.end(), "jawOpen");
  if (it == names.end()) throw Error("the face model has no jawOpen expression");
  return static_cast<int>(it - names.begin());
}

std::vector<MouthOpenJpegFrame> render_mouth_open_frames(const FaceModel& model,
                                                         uint64_t identity_seed) {
  MouthOpenSetup setup;
  setup.identity_seed = identity_seed;
  const MouthOpenClip clip(model, setup);
  std::vector<MouthOpenJpegFrame> out;
  for (int i = 0; i < clip.num_frames(); ++i) {
    const MouthOpenFrame f = clip.frame(i);
    std::vector<uint8_t> jpeg;
    cv::imencode(".jpg", f.image, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85});
    out.push_back({cv::imdecode(jpeg, cv::IMREAD_COLOR), f.jaw_open, f.timestamp_us});
  }
  return out;
}

std::vector<MouthOpenSolved> solve_mouth_open_clip(const FaceModel& model,
                                                   const std::vector<MouthOpenJpegFrame>& frames,
                                                   const MouthOpenSolve& how) {
  const MouthOpenScript script;
  FaceTracker tracker(make_dlib_landmark_detector(), LandmarkModelPoints::from_model(model));
  ExpressionSolver solver(model);
  if (!how.identity.empty()) solver.set_identity(how.identity);
  const LandmarkFitter fitter(model);
  const ShapeMethods methods(fitter);
  std::vector<MouthOpenSolved> out;
  for (size_t i = 0; i < frames.size(); ++i) {
    const MouthOpenJpegFrame& f = frames[i];
    const TrackedFace face = tracker.track(f.image, f.timestamp_us, i);
    // The clip's focal length is its width, PoseIntrinsics' default (as the daemon's).
    const PoseIntrinsics k = PoseIntrinsics::for_image(f.image.size());
    if (how.identity.empty()) {
      if (static_cast<int>(i) < how.neutral_frame) continue;
      if (static_cast<int>(i) == how.neutral_frame) {
        if (!face.found)
          throw Error("mouth-open clip: no face in the neutral frame " + std::to_string(i));
        solver.set_identity(
            methods.reconstruct(kDefaultShapeMethod, {FaceView::of_points(f.image, face.landmarks.points, k)})
                .vertices);
        if (how.calibrate)
          solver.calibrate_neutral(face.landmarks.points, face.pose, k, face.landmarks.mesh468);
      }
    }
    MouthOpenSolved s;
    s.t_s = i / script.fps;
    s.true_jaw_open = f.jaw_open;
    s.found = face.found;
    s.detected = face.detected;
    if (face.found)
      s.weights = solver.solve(face.landmarks.points, face.pose, k, face.landmarks.mesh468).weights;
    out.push_back(std::move(s));
  }
  return out;
}

MouthOpenScore score_mouth_open_clip(const FaceModel& model,
                                     const std::vector<MouthOpenSolved>& frames) {
  const MouthOpenScript script;
  const int jaw = jaw_open_index(model);
  MouthOpenScore score;
  std::vector<double> open;
  double error = 0;
  for (const MouthOpenSolved& s : frames) {
    if (!s.found) continue;
    ++score.solved_frames;
    for (int j = 0; j < static_cast<int>(s.weights.size()); ++j)
      error += std::fabs(s.weights[j] - (j == jaw ? s.true_jaw_open : 0.0));
    if (script.held_open(s.t_s)) open.push_back(s.weights[jaw]);
    if (script.closed_after(s.t_s, 0.3)) {
      ++score.closed_again_frames;
      score.closed_again_max = std::max<double>(score.closed_again_max, s.weights[jaw]);
    }
  }
  if (score.solved_frames > 0) score.weight_error = error / score.solved_frames;
  std::sort(open.begin(), open.end());
  score.held_open_frames = static_cast<int>(open.size());
  if (!open.empty())
    score.held_open_median = open[open.size() / 2], score.held_open_min = open.front();
  return score;
}

}  // namespace headcast
