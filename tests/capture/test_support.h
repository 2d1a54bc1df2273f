#pragma once
// Helpers shared by the capture tests: temporary folders, test media made at test time,
// and the 32-cell binary code that the V4L2 emulator's pattern (and our test media)
// carries in its top eighth, so a test can tell exactly which frame it got.
#include <chrono>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace headcast::capture::testing {

class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Writes `value` as 32 black/white cells across the top eighth of `bgr`.
void draw_code(cv::Mat& bgr, uint32_t value);
// Reads it back (tolerant of JPEG noise).
uint32_t read_code(const cv::Mat& bgr);

// A frame for test media: colour `bgr_fill` with `value`'s code on top.
cv::Mat coded_frame(int width, int height, uint32_t value, const cv::Scalar& fill);

// An MJPG .avi of `frames` coded frames (code = frame index) at `fps`.
void write_test_video(const std::string& path, int frames, double fps, int width = 320, int height = 240);

// Writes `text` to `path` at once (replacing it), for the emulator's control file.
void write_file(const std::string& path, const std::string& text);

// True when the test binary runs with the V4L2 emulator preloaded (ctest sets LD_PRELOAD).
bool emulator_loaded();

int64_t steady_now_us();

}  // namespace headcast::capture::testing
