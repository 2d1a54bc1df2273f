#include "test_support.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace headcast::capture::testing {

TempDir::TempDir() {
  std::string tmpl = (std::filesystem::temp_directory_path() / "headcast-capture-XXXXXX").string();
  if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
  path_ = tmpl;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

void draw_code(cv::Mat& bgr, uint32_t value) {
  const int w = bgr.cols, strip = bgr.rows / 8;
  for (int bit = 0; bit < 32; ++bit) {
    const bool on = (value >> (31 - bit)) & 1u;
    bgr(cv::Rect(bit * w / 32, 0, (bit + 1) * w / 32 - bit * w / 32, strip))
        .setTo(on ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0));
  }
}

uint32_t read_code(const cv::Mat& bgr) {
  const int w = bgr.cols, strip = bgr.rows / 8;
  uint32_t value = 0;
  for (int bit = 0; bit < 32; ++bit) {
    const int x0 = bit * w / 32, x1 = (bit + 1) * w / 32;
    // The cell's centre half, away from edges that JPEG ringing blurs.
    const cv::Rect centre(x0 + (x1 - x0) / 4, strip / 4, std::max(1, (x1 - x0) / 2), std::max(1, strip / 2));
    const cv::Scalar mean = cv::mean(bgr(centre));
    value = (value << 1) | ((mean[0] + mean[1] + mean[2]) / 3 > 128 ? 1u : 0u);
  }
  return value;
}

cv::Mat coded_frame(int width, int height, uint32_t value, const cv::Scalar& fill) {
  cv::Mat m(height, width, CV_8UC3, fill);
  draw_code(m, value);
  return m;
}

void write_test_video(const std::string& path, int frames, double fps, int width, int height) {
  cv::VideoWriter writer(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                         cv::Size(width, height));
  if (!writer.isOpened()) throw std::runtime_error("cannot write test video " + path);
  for (int i = 0; i < frames; ++i)
    writer.write(coded_frame(width, height, static_cast<uint32_t>(i), cv::Scalar(40, 160, 90)));
}

void write_file(const std::string& path, const std::string& text) {
  // Write a neighbour and rename it over: the emulator never reads a half-written file.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
  }
  std::rename(tmp.c_str(), path.c_str());
}

bool emulator_loaded() { return dlsym(RTLD_DEFAULT, "headcast_v4l2_emu_control") != nullptr; }

int64_t steady_now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace headcast::capture::testing
