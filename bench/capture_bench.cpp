// Decode cost per camera frame: what capture/ spends before a frame reaches the tracker.
// MJPEG via libjpeg-turbo (the V4L2 path) with cv::imdecode for comparison, and
// YUYV -> BGR, at the two webcam sizes. Frames are generated in memory.
#include <turbojpeg.h>

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/frame_decode.h"

namespace {

// Something with a webcam's statistics (smooth shading, edges, sensor noise), so JPEG
// sizes and decode times are realistic rather than those of a flat test card.
cv::Mat camera_like_image(int width, int height) {
  cv::Mat img(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(60 + 100 * x / width),
                                          static_cast<uchar>(80 + 90 * y / height),
                                          static_cast<uchar>(120 + 60 * (x + y) / (width + height)));
  cv::circle(img, {width / 2, height / 2}, height / 3, cv::Scalar(170, 190, 220), cv::FILLED);
  cv::rectangle(img, cv::Rect(width / 10, height / 8, width / 5, height / 2), cv::Scalar(40, 40, 50), cv::FILLED);
  cv::Mat noise(img.size(), img.type());
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(6));
  img += noise;
  return img;
}

std::vector<uint8_t> webcam_jpeg(int width, int height) {
  const cv::Mat img = camera_like_image(width, height);
  tjhandle h = tjInitCompress();
  unsigned char* buf = nullptr;
  unsigned long size = 0;
  tjCompress2(h, img.data, width, static_cast<int>(img.step[0]), height, TJPF_BGR, &buf, &size, TJSAMP_422, 85, 0);
  std::vector<uint8_t> out(buf, buf + size);
  tjFree(buf);
  tjDestroy(h);
  return out;
}

void BM_MjpegDecodeTurbo(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const std::vector<uint8_t> jpeg = webcam_jpeg(w, h);
  headcast::capture::JpegDecoder decoder;
  cv::Mat bgr;
  for (auto _ : state) {
    if (!decoder.decode(jpeg.data(), jpeg.size(), bgr)) state.SkipWithError("decode failed");
    benchmark::DoNotOptimize(bgr.data);
  }
  state.counters["jpeg_kB"] = static_cast<double>(jpeg.size()) / 1024.0;
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_MjpegDecodeOpenCv(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const std::vector<uint8_t> jpeg = webcam_jpeg(w, h);
  cv::Mat bgr;
  for (auto _ : state) {
    bgr = cv::imdecode(jpeg, cv::IMREAD_COLOR);
    benchmark::DoNotOptimize(bgr.data);
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_YuyvToBgr(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  cv::Mat yuyv(h, w, CV_8UC2);
  cv::randu(yuyv, cv::Scalar::all(16), cv::Scalar::all(235));
  cv::Mat bgr;
  for (auto _ : state) {
    headcast::capture::decode_yuyv(yuyv.data, yuyv.total() * 2, w, h, w * 2, bgr);
    benchmark::DoNotOptimize(bgr.data);
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_MjpegDecodeTurbo)->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MjpegDecodeOpenCv)->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_YuyvToBgr)->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
