#pragma once
// Produces the emulated camera's frames: BGR pictures from a test pattern, a video file or
// a folder of images, encoded as the driver would deliver them (YUYV or MJPEG), with
// optional damage for corrupt-frame tests.
//
// The test pattern (what tests check): the top eighth of the frame is 32 equal cells
// holding the frame's sequence number in binary, most significant bit on the left,
// white = 1, black = 0. Below it, eight vertical colour bars, left to right: white,
// yellow, cyan, green, magenta, red, blue, black (full-intensity BGR values).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

namespace headcast::v4l2emu {

class FrameSynth {
 public:
  FrameSynth();
  ~FrameSynth();
  FrameSynth(const FrameSynth&) = delete;
  FrameSynth& operator=(const FrameSynth&) = delete;

  // `source`: "" or "pattern", a video file, or a directory of images. An unreadable
  // source falls back to the pattern with a message on stderr.
  void set_source(const std::string& source);
  // The bytes of frame `sequence` as `fourcc` (V4L2_PIX_FMT_YUYV or _MJPEG), damaged when
  // `corrupt_every` > 0 and (sequence + 1) is a multiple of it: alternately truncated
  // (MJPEG to 40%, YUYV to half) and, for MJPEG, with a broken frame header.
  std::vector<uint8_t> produce(uint32_t fourcc, int width, int height, uint32_t sequence,
                               int corrupt_every);

 private:
  cv::Mat picture(int width, int height, uint32_t sequence);
  std::vector<uint8_t> encode_mjpeg(const cv::Mat& bgr);

  std::string source_;
  cv::VideoCapture video_;
  std::vector<std::string> images_;
  size_t next_image_ = 0;
  void* jpeg_ = nullptr;  // tjhandle
};

// Draws the documented test pattern into `bgr` (CV_8UC3).
void draw_test_pattern(cv::Mat& bgr, uint32_t sequence);

// BGR to packed YUYV with BT.601 limited-range coefficients, the inverse of what drivers
// and OpenCV's COLOR_YUV2BGR_YUYV assume.
void bgr_to_yuyv(const cv::Mat& bgr, uint8_t* out);

}  // namespace headcast::v4l2emu
