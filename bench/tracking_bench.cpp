// Tracking cost per camera frame, everything from the MJPEG bytes on: capture's JPEG
// decoder, then FaceTracker::track (shape predictor from the previous frame, head pose,
// the appearance check, and the detector whenever it runs), optionally FrameSelector.
//
// The frames are the synthetic head turn (tools/eval/synthetic_head_turn.h: 1 s still,
// then yaw 0 -> -40 -> +40 -> 0 over 9 s, 150 frames at 15 fps) rendered at the two webcam
// sizes with a little sensor noise and JPEG-encoded in memory, played in a loop (the
// script ends where it starts). Each run is 450 frames, three loops, so detections are
// amortised exactly as they happen on such a video (the counter detections_per_frame).
// One thread: OpenCV's own thread pool is switched off.
//
// Breakdown benchmarks: the detector alone (at full size and at the tracker's 400 px short
// side), and one shape-predictor fit + pose.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/frame_decode.h"
#include "core/landmarks/head_pose.h"
#include "core/landmarks/landmark_detector.h"
#include "core/landmarks/landmarker.h"
#include "core/model/face_model.h"
#include "core/tracking/face_tracker.h"
#include "core/tracking/frame_selector.h"
#include "tools/eval/synthetic_head_turn.h"

namespace {

using namespace headcast;

constexpr int kFramesPerRun = 450;

const FaceModel& model() {
  static const FaceModel m = FaceModel::load(std::string(HEADCAST_BENCH_DATA_DIR) + "/ict");
  return m;
}

const LandmarkModelPoints& model_points() {
  static const LandmarkModelPoints p = LandmarkModelPoints::from_model(model());
  return p;
}

struct Clip {
  std::vector<std::vector<uint8_t>> jpegs;
  std::vector<HeadTurnFrame> frames;
};

// Rendered once per size (a few seconds at 1280x720).
const Clip& clip(int width, int height) {
  static std::map<std::pair<int, int>, Clip> clips;
  Clip& c = clips[{width, height}];
  if (!c.jpegs.empty()) return c;
  SubjectSetup setup;
  setup.width = width;
  setup.height = height;
  const SyntheticSubject subject(model(), setup);
  c.frames = head_turn_frames(HeadTurnScript{});
  cv::RNG rng(7);
  for (const HeadTurnFrame& f : c.frames) {
    cv::Mat img = subject.render(f.rotation).image;
    cv::Mat noise(img.size(), CV_16SC3);
    rng.fill(noise, cv::RNG::NORMAL, 0, 2.0);  // a webcam's sensor noise, for realistic JPEGs
    cv::Mat noisy;
    cv::add(img, noise, noisy, cv::noArray(), CV_8UC3);
    std::vector<uint8_t> jpeg;
    cv::imencode(".jpg", noisy, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85});
    c.jpegs.push_back(std::move(jpeg));
  }
  return c;
}

void track_frames(benchmark::State& state, bool select, Landmarker landmarker = Landmarker::kDlib) {
  cv::setNumThreads(1);
  const int w = int(state.range(0)), h = int(state.range(1));
  const Clip& c = clip(w, h);
  FaceTracker tracker(make_landmark_detector(landmarker), model_points());
  FrameSelector selector;
  capture::JpegDecoder decoder;
  cv::Mat bgr;
  size_t i = 0, found = 0;
  size_t jpeg_bytes = 0;
  for (auto _ : state) {
    const size_t k = i % c.jpegs.size();
    const std::vector<uint8_t>& jpeg = c.jpegs[k];
    jpeg_bytes += jpeg.size();
    if (!decoder.decode(jpeg.data(), jpeg.size(), bgr)) state.SkipWithError("decode failed");
    const TrackedFace t = tracker.track(bgr, c.frames[k].timestamp_us + int64_t(i / c.jpegs.size()) * 10'000'000, i);
    if (select) benchmark::DoNotOptimize(selector.offer(bgr, t));
    found += t.found;
    ++i;
  }
  const TrackerStats& st = tracker.stats();
  state.counters["detections_per_frame"] = double(st.detections) / double(i);
  state.counters["refits_per_frame"] = double(st.refits) / double(i);
  state.counters["found_fraction"] = double(found) / double(i);
  state.counters["jpeg_kB"] = double(jpeg_bytes) / double(i) / 1024.0;
}

void BM_DecodeAndTrack(benchmark::State& state) { track_frames(state, false); }
void BM_DecodeTrackAndSelect(benchmark::State& state) { track_frames(state, true); }
// The mesh landmarker: BlazeFace when the face is lost, else the 468-point network from
// the previous frame's ROI.
void BM_DecodeAndTrackMesh(benchmark::State& state) { track_frames(state, false, Landmarker::kMesh); }
// The hybrid landmarker: the mesh's tracking and 468 points, plus dlib's shape predictor.
void BM_DecodeAndTrackHybrid(benchmark::State& state) {
  track_frames(state, false, Landmarker::kHybrid);
}

void BM_DecodeOnly(benchmark::State& state) {
  cv::setNumThreads(1);
  const Clip& c = clip(int(state.range(0)), int(state.range(1)));
  capture::JpegDecoder decoder;
  cv::Mat bgr;
  size_t i = 0;
  for (auto _ : state) {
    const std::vector<uint8_t>& jpeg = c.jpegs[i++ % c.jpegs.size()];
    if (!decoder.decode(jpeg.data(), jpeg.size(), bgr)) state.SkipWithError("decode failed");
    benchmark::DoNotOptimize(bgr.data);
  }
}

// range(2): 1 = downscaled to a 400 px short side as FaceTracker does, 0 = full size.
void BM_DetectorOnly(benchmark::State& state) {
  cv::setNumThreads(1);
  const Clip& c = clip(int(state.range(0)), int(state.range(1)));
  const auto detector = make_dlib_landmark_detector();
  cv::Mat bgr = cv::imdecode(c.jpegs[0], cv::IMREAD_COLOR), input = bgr;
  if (state.range(2) != 0) {
    const double s = 400.0 / std::min(bgr.cols, bgr.rows);
    if (s < 1) cv::resize(bgr, input, {}, s, s, cv::INTER_AREA);
  }
  size_t faces = 0;
  for (auto _ : state) faces += detector->detect(input).size();
  state.counters["faces"] = double(faces) / double(state.iterations());
}

void BM_FitAndPose(benchmark::State& state) {
  cv::setNumThreads(1);
  const Clip& c = clip(int(state.range(0)), int(state.range(1)));
  const auto detector = make_dlib_landmark_detector();
  const cv::Mat bgr = cv::imdecode(c.jpegs[0], cv::IMREAD_COLOR);
  const std::vector<FaceLandmarks> faces = detector->detect(bgr);
  if (faces.empty()) {
    state.SkipWithError("no face in the first frame");
    return;
  }
  const PoseIntrinsics k = PoseIntrinsics::for_image(bgr.size());
  for (auto _ : state) {
    const FaceLandmarks f = detector->fit(bgr, faces[0].box);
    benchmark::DoNotOptimize(estimate_head_pose(f.points, model_points(), k, JawHandling::kAllPoints));
  }
}

}  // namespace

BENCHMARK(BM_DecodeAndTrack)->Args({640, 480})->Args({1280, 720})->Iterations(kFramesPerRun)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeTrackAndSelect)->Args({640, 480})->Args({1280, 720})->Iterations(kFramesPerRun)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeAndTrackMesh)->Args({640, 480})->Args({1280, 720})->Iterations(kFramesPerRun)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeAndTrackHybrid)->Args({640, 480})->Args({1280, 720})->Iterations(kFramesPerRun)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeOnly)->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectorOnly)->Args({640, 480, 0})->Args({640, 480, 1})->Args({1280, 720, 0})->Args({1280, 720, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitAndPose)->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
