// Live expression cost (issue 12: expression weights at >= 25 per second, tracking plus
// expression <= 10 ms per 640x480 frame on one thread).
//
// BM_ExpressionSolve: one ExpressionSolver::solve on 68 landmarks (dlib) or 68 + 468 dense
//   points (the mesh landmarker), projected from the ICT model with a jaw half open.
// BM_DecodeTrackAndExpression: what the daemon's tracking thread does per frame, from the
//   MJPEG bytes on: decode, FaceTracker::track (dlib) and LiveExpression::solve, on the
//   synthetic mouth-open clip (tools/mouth_open_clip.h) at 640x480, played in a loop;
//   BM_DecodeAndTrack is the same without the solve, for the difference; the *Hybrid
//   pair the same with the default landmarker (core/landmarks/landmarker.h).
// One thread: OpenCV's own thread pool is switched off.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "capture/frame_decode.h"
#include "core/expression/expression_solver.h"
#include "core/expression/live_expression.h"
#include "core/landmarks/landmarker.h"
#include "core/landmarks/mesh_ict_correspondence.h"
#include "core/model/face_model.h"
#include "core/tracking/face_tracker.h"
#include "tools/mouth_open_clip.h"

namespace {

using namespace headcast;

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_BENCH_DATA_DIR) + "/ict");
  return m;
}

const MeshIctCorrespondence& correspondence() {
  static const MeshIctCorrespondence c =
      MeshIctCorrespondence::load(std::string(HEADCAST_BENCH_DATA_DIR) + "/mediapipe/ict_correspondence.txt");
  return c;
}

void BM_ExpressionSolve(benchmark::State& state) {
  const bool dense = state.range(0) != 0;
  std::vector<float> w(model().num_expressions(), 0.f);
  for (int j = 0; j < model().num_expressions(); ++j)
    if (model().expression_names()[j] == "jawOpen") w[j] = 0.5f;
  const std::vector<float> shape = model().shape({}, w);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int v : model().landmark_vertices()) centre += Eigen::Vector3d(shape[3 * v], shape[3 * v + 1], shape[3 * v + 2]);
  const Camera cam = Camera::looking_at_head(640, 480, 2 * std::atan(0.5) * 180 / M_PI, 50, centre / 68);
  std::array<cv::Point2f, 68> lm;
  for (int i = 0; i < 68; ++i) {
    const int v = model().landmark_vertices()[i];
    const Eigen::Vector2d p = cam.project(Eigen::Vector3d(shape[3 * v], shape[3 * v + 1], shape[3 * v + 2]));
    lm[i] = {float(p.x()), float(p.y())};
  }
  std::vector<cv::Point3f> mesh;
  if (dense)
    for (const Eigen::Vector3d& x : correspondence().points(shape)) {
      const Eigen::Vector2d p = cam.project(x);
      mesh.emplace_back(float(p.x()), float(p.y()), 0.f);
    }
  const PoseIntrinsics k = PoseIntrinsics::for_image({640, 480});
  const HeadPose pose = estimate_head_pose(lm, LandmarkModelPoints::from_model(model()), k, JawHandling::kAllPoints);
  const ExpressionSolver solver(model(), {}, dense ? &correspondence() : nullptr);
  for (auto _ : state) benchmark::DoNotOptimize(solver.solve(lm, pose, k, mesh).weights.data());
  state.counters["solves_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

const std::vector<std::vector<uint8_t>>& clip_jpegs() {
  static const std::vector<std::vector<uint8_t>> jpegs = [] {
    const MouthOpenClip clip(model());
    std::vector<std::vector<uint8_t>> out;
    cv::RNG rng(7);
    for (int i = 0; i < clip.num_frames(); ++i) {
      cv::Mat img = clip.frame(i).image, noise(img.size(), CV_16SC3), noisy;
      rng.fill(noise, cv::RNG::NORMAL, 0, 2.0);  // a webcam's sensor noise, as tracking_bench
      cv::add(img, noise, noisy, cv::noArray(), CV_8UC3);
      std::vector<uint8_t> jpeg;
      cv::imencode(".jpg", noisy, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85});
      out.push_back(std::move(jpeg));
    }
    return out;
  }();
  return jpegs;
}

void track_frames(benchmark::State& state, bool expression, Landmarker landmarker = Landmarker::kDlib) {
  cv::setNumThreads(1);
  const auto& jpegs = clip_jpegs();
  FaceTracker tracker(make_landmark_detector(landmarker), LandmarkModelPoints::from_model(model()));
  // With the 468 points the solve uses them too, as the daemon's (service/pipeline.cpp).
  LiveExpression live(model(), 0, landmarker == Landmarker::kDlib ? nullptr : &correspondence());
  capture::JpegDecoder decoder;
  cv::Mat bgr;
  size_t i = 0, solved = 0;
  for (auto _ : state) {
    const auto& jpeg = jpegs[i % jpegs.size()];
    if (!decoder.decode(jpeg.data(), jpeg.size(), bgr)) state.SkipWithError("decode failed");
    const TrackedFace t = tracker.track(bgr, int64_t(i) * 66'667, i);
    if (expression) solved += !live.solve(t, bgr.size()).empty();
    ++i;
  }
  state.counters["detections_per_frame"] = double(tracker.stats().detections) / double(i);
  if (expression) state.counters["solved_fraction"] = double(solved) / double(i);
}

void BM_DecodeTrackAndExpression(benchmark::State& state) { track_frames(state, true); }
void BM_DecodeAndTrack(benchmark::State& state) { track_frames(state, false); }
// The default landmarker (hybrid: the mesh's tracking and 468 points, dlib's 68).
void BM_DecodeTrackAndExpressionHybrid(benchmark::State& state) {
  track_frames(state, true, Landmarker::kHybrid);
}
void BM_DecodeAndTrackHybrid(benchmark::State& state) { track_frames(state, false, Landmarker::kHybrid); }

}  // namespace

BENCHMARK(BM_ExpressionSolve)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
// 4 loops of the 69-frame clip, so detections are amortised as on the video.
BENCHMARK(BM_DecodeTrackAndExpression)->Iterations(276)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeAndTrack)->Iterations(276)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeTrackAndExpressionHybrid)->Iterations(276)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeAndTrackHybrid)->Iterations(276)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
