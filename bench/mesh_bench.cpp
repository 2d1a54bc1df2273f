// MediaPipe's face networks in OpenCV DNN, one thread: the 468-point landmark network
// alone on a 192x192 crop (the target: <= 4 ms per face), with the ROI crop and
// the mapping back to the image, and BlazeFace on a 640x480 frame (letterbox + network +
// decoding). The input is the bundled sample photo.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/landmarks/blazeface.h"
#include "core/landmarks/face_mesh.h"

namespace {

using namespace headcast;

const cv::Mat& photo() {
  static const cv::Mat m =
      cv::imread(std::string(HEADCAST_BENCH_DATA_DIR) + "/samples/frontal.jpg");
  return m;
}

FaceRoi photo_roi(BlazeFace& detector) {
  const auto faces = detector.detect(photo());
  return faces.empty() ? FaceRoi{} : roi_from_detection(faces[0]);
}

void BM_LandmarkNetworkOnly(benchmark::State& state) {
  cv::setNumThreads(1);
  BlazeFace detector;
  FaceMeshNetwork net;
  const FaceRoi roi = photo_roi(detector);
  if (roi.size <= 0) return state.SkipWithError("no face in the sample photo");
  const cv::Mat crop = roi.crop(photo(), FaceMeshNetwork::kInputSize);
  cv::Mat points;
  float logit = 0;
  for (auto _ : state) {
    net.run_crop(crop, points, logit);
    benchmark::DoNotOptimize(points.data);
  }
}

void BM_LandmarkNetworkWithCrop(benchmark::State& state) {
  cv::setNumThreads(1);
  BlazeFace detector;
  FaceMeshNetwork net;
  const FaceRoi roi = photo_roi(detector);
  if (roi.size <= 0) return state.SkipWithError("no face in the sample photo");
  for (auto _ : state) benchmark::DoNotOptimize(net.run(photo(), roi).presence);
}

void BM_BlazeFaceDetect(benchmark::State& state) {
  cv::setNumThreads(1);
  BlazeFace detector;
  size_t faces = 0;
  for (auto _ : state) faces += detector.detect(photo()).size();
  state.counters["faces"] = double(faces) / double(state.iterations());
}

}  // namespace

BENCHMARK(BM_LandmarkNetworkOnly)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LandmarkNetworkWithCrop)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BlazeFaceDetect)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
