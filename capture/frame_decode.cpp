#include "capture/frame_decode.h"

#include <turbojpeg.h>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"

namespace headcast::capture {

void prepare_output(cv::Mat& out, int rows, int cols, int type) {
  if (out.u != nullptr && out.u->refcount > 1) out.release();
  out.create(rows, cols, type);
}

JpegDecoder::JpegDecoder() : handle_(tjInitDecompress()) {
  if (handle_ == nullptr) throw Error(std::string("Cannot start the JPEG decoder: ") + tjGetErrorStr());
}

JpegDecoder::~JpegDecoder() {
  if (handle_) tjDestroy(static_cast<tjhandle>(handle_));
}

bool JpegDecoder::decode(const uint8_t* data, size_t size, cv::Mat& bgr, std::string* why) {
  if (handle_ == nullptr && (handle_ = tjInitDecompress()) == nullptr) {
    if (why) *why = "the JPEG decoder could not start (out of memory?)";
    return false;
  }
  const tjhandle h = static_cast<tjhandle>(handle_);
  if (why) why->clear();
  auto failed = [&](const char* stage) {
    if (why) *why = std::string(stage) + ": " + tjGetErrorStr2(h);
    // libjpeg-turbo 2.1 leaves a handle whose header parse failed in a state where every
    // later frame fails the same way; a fresh handle costs microseconds.
    tjDestroy(h);
    handle_ = tjInitDecompress();  // if this fails, the next decode() retries
    return false;
  };
  if (data == nullptr || size < 4 || data[0] != 0xFF || data[1] != 0xD8) {
    if (why) *why = "not a JPEG (no start-of-image marker)";
    return false;
  }
  int width = 0, height = 0, subsamp = 0, colorspace = 0;
  if (tjDecompressHeader3(h, data, static_cast<unsigned long>(size), &width, &height, &subsamp,
                          &colorspace) != 0)
    return failed("header");
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    if (why) *why = "implausible JPEG size";
    return false;
  }
  prepare_output(bgr, height, width, CV_8UC3);
  // STOPONWARNING: libjpeg "recovers" from a truncated file by painting grey; we want to
  // know and drop the frame. FASTDCT: the integer IDCT is ~10% faster and its error is far
  // below a webcam's compression noise.
  const int flags = TJFLAG_STOPONWARNING | TJFLAG_FASTDCT;
  if (tjDecompress2(h, data, static_cast<unsigned long>(size), bgr.data, width,
                    static_cast<int>(bgr.step[0]), height, TJPF_BGR, flags) != 0)
    return failed(tjGetErrorCode(h) == TJERR_WARNING ? "corrupt data" : "decode");
  return true;
}

bool decode_yuyv(const uint8_t* data, size_t size, int width, int height, int stride,
                 cv::Mat& bgr) {
  if (data == nullptr || width <= 0 || height <= 0 || (width & 1) != 0) return false;
  if (stride < width * 2) stride = width * 2;
  if (size < static_cast<size_t>(stride) * (height - 1) + static_cast<size_t>(width) * 2)
    return false;
  const cv::Mat yuyv(height, width, CV_8UC2, const_cast<uint8_t*>(data), static_cast<size_t>(stride));
  prepare_output(bgr, height, width, CV_8UC3);
  cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
  return true;
}

}  // namespace headcast::capture
