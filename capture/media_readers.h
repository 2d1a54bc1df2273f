#pragma once
// The two FrameReaders behind file: and images:. Both throw headcast::Error at
// construction for a missing or unreadable input, so a typo fails at start-up.
#include <memory>
#include <string>
#include <vector>

#include <opencv2/videoio.hpp>

#include "capture/frame_decode.h"
#include "capture/playback_source.h"

namespace headcast::capture {

// A video file decoded by OpenCV's FFmpeg backend.
class VideoFileReader : public FrameReader {
 public:
  // fps_override > 0 replaces the container's frame rate (some files carry none).
  // A file whose declared frame size is over `limits` is refused (headcast::Error).
  explicit VideoFileReader(const std::string& path, double fps_override = 0,
                           const DecodeLimits& limits = {});
  bool grab() override { return capture_.grab(); }
  bool retrieve(cv::Mat& bgr) override;
  bool rewind() override;
  double fps() const override { return fps_; }
  std::string describe() const override;

 private:
  std::string path_;
  cv::VideoCapture capture_;
  double fps_ = 30;
  int width_ = 0, height_ = 0;
  long frames_ = 0;
  DecodeLimits limits_;
};

// Still images in a directory, in name order (files with other extensions are ignored).
class ImageDirReader : public FrameReader {
 public:
  // JPEG stills go through JpegDecoder (header checked before decoding); other formats
  // through OpenCV, checked by size after decoding.
  ImageDirReader(const std::string& dir, double fps, const DecodeLimits& limits = {});
  bool grab() override;
  bool retrieve(cv::Mat& bgr) override;
  bool rewind() override;
  double fps() const override { return fps_; }
  std::string describe() const override;

  const std::vector<std::string>& files() const { return files_; }

 private:
  std::string dir_;
  std::vector<std::string> files_;
  size_t next_ = 0;  // index of the file the next grab() moves to
  double fps_;
  JpegDecoder jpeg_;
};

}  // namespace headcast::capture
