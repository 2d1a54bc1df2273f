#pragma once
// Turns raw camera buffers (MJPEG or YUYV bytes) into BGR images. Corrupt input is
// reported, never delivered: a half-decoded JPEG (grey bottom half) is worse for a face
// tracker than a missing frame.
#include <cstddef>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace headcast::capture {

// Makes `out` a rows x cols matrix of `type`, reusing its memory only when nobody else
// holds a reference to it: a caller that kept the previous frame must not see it change.
void prepare_output(cv::Mat& out, int rows, int cols, int type);

// One libjpeg-turbo decompressor, reused for every frame (creating one per frame costs
// more than decoding a small frame). Not thread-safe: one per source.
class JpegDecoder {
 public:
  JpegDecoder();
  ~JpegDecoder();
  JpegDecoder(const JpegDecoder&) = delete;
  JpegDecoder& operator=(const JpegDecoder&) = delete;

  // Decodes a whole JPEG into BGR. Returns false, with the reason in `why` (if given), for
  // an unreadable header or any libjpeg warning (truncated data, corrupt entropy code).
  bool decode(const uint8_t* data, size_t size, cv::Mat& bgr, std::string* why = nullptr);

 private:
  void* handle_;  // tjhandle; void* keeps turbojpeg.h out of this header
};

// Converts packed YUYV (4:2:2, `stride` bytes per row) to BGR. Returns false when `size`
// is too small for width x height (a short buffer from the driver).
bool decode_yuyv(const uint8_t* data, size_t size, int width, int height, int stride,
                 cv::Mat& bgr);

}  // namespace headcast::capture
