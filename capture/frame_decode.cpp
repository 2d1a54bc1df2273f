#include "capture/frame_decode.h"

#include <turbojpeg.h>

#include <opencv2/imgproc.hpp>

#include "capture/capture_log.h"
#include "core/common/error.h"

namespace headcast::capture {

void prepare_output(cv::Mat& out, int rows, int cols, int type) {
  if (out.u != nullptr && out.u->refcount > 1) out.release();
  out.create(rows, cols, type);
}

const char* refusal_name(Refusal r) {
  switch (r) {
    case Refusal::kNone:
      return "none";
    case Refusal::kNotJpeg:
      return "not_jpeg";
    case Refusal::kBadHeader:
      return "bad_header";
    case Refusal::kTooLarge:
      return "too_large";
    case Refusal::kLargerThanCamera:
      return "larger_than_camera";
    case Refusal::kCorrupt:
      return "corrupt";
    case Refusal::kDecoderUnavailable:
      return "decoder_unavailable";
  }
  return "unknown";
}

uint64_t DecodeCounts::total() const {
  uint64_t n = 0;
  for (int r = 1; r < kNumRefusals; ++r) n += refused[r].load(std::memory_order_relaxed);
  return n;
}

DecodeCounts& process_decode_counts() {
  static DecodeCounts counts;
  return counts;
}

Refusal check_frame_size(int width, int height, const DecodeLimits& limits, std::string* why) {
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  if (width <= 0 || height <= 0) {
    if (why) *why = "the JPEG declares an empty size (" + size + ")";
    return Refusal::kBadHeader;
  }
  const uint64_t pixels = static_cast<uint64_t>(width) * static_cast<uint64_t>(height);
  if (pixels > limits.max_pixels || width > limits.max_side || height > limits.max_side) {
    if (why)
      *why = "frame of " + size + " pixels is over the limit of " +
             std::to_string(limits.max_pixels) + " pixels (max side " +
             std::to_string(limits.max_side) + ")";
    return Refusal::kTooLarge;
  }
  if (limits.expected_width > 0 && limits.expected_height > 0 &&
      (width > limits.max_oversize * limits.expected_width ||
       height > limits.max_oversize * limits.expected_height)) {
    if (why)
      *why = "frame of " + size + " pixels is far larger than the camera's configured " +
             std::to_string(limits.expected_width) + "x" + std::to_string(limits.expected_height);
    return Refusal::kLargerThanCamera;
  }
  return Refusal::kNone;
}

JpegDecoder::JpegDecoder(DecodeLimits limits, DecodeCounts* counts)
    : handle_(tjInitDecompress()), limits_(limits), counts_(counts) {
  if (handle_ == nullptr) throw Error(std::string("Cannot start the JPEG decoder: ") + tjGetErrorStr());
}

JpegDecoder::~JpegDecoder() {
  if (handle_) tjDestroy(static_cast<tjhandle>(handle_));
}

bool JpegDecoder::refuse(Refusal r, const std::string& reason, std::string* why) {
  last_ = r;
  if (counts_) counts_->count(r);
  if (why) *why = reason;
  if (logging_) {
    uint64_t suppressed = 0;
    if (log_limits_[static_cast<int>(r)].should_log(suppressed))
      capture_log(
          CaptureLogLevel::kWarn,
          "frame refused (" + std::string(refusal_name(r)) + "): " + reason +
              (suppressed ? " (" + std::to_string(suppressed) + " more of this kind not logged)"
                          : ""));
  }
  return false;
}

bool JpegDecoder::decode(const uint8_t* data, size_t size, cv::Mat& bgr, std::string* why) {
  last_ = Refusal::kNone;
  if (why) why->clear();
  if (handle_ == nullptr && (handle_ = tjInitDecompress()) == nullptr)
    return refuse(Refusal::kDecoderUnavailable, "the JPEG decoder could not start (out of memory?)",
                  why);
  const tjhandle h = static_cast<tjhandle>(handle_);
  // turbojpeg formats libjpeg's messages (warnings included) into its error string
  // instead of printing them: they reach the log through refuse(), never raw stderr.
  auto failed = [&](Refusal r, const char* stage) {
    const std::string message = std::string(stage) + ": " + tjGetErrorStr2(h);
    // libjpeg-turbo 2.1 leaves a handle whose header parse failed in a state where every
    // later frame fails the same way; a fresh handle costs microseconds.
    tjDestroy(h);
    handle_ = tjInitDecompress();  // if this fails, the next decode() retries
    return refuse(r, message, why);
  };
  if (data == nullptr || size < 4 || data[0] != 0xFF || data[1] != 0xD8)
    return refuse(Refusal::kNotJpeg, "not a JPEG (no start-of-image marker)", why);
  int width = 0, height = 0, subsamp = 0, colorspace = 0;
  if (tjDecompressHeader3(h, data, static_cast<unsigned long>(size), &width, &height, &subsamp,
                          &colorspace) != 0)
    return failed(Refusal::kBadHeader, "unreadable JPEG header");
  std::string reason;
  if (const Refusal r = check_frame_size(width, height, limits_, &reason); r != Refusal::kNone)
    return refuse(r, reason, why);  // before prepare_output: nothing allocated for it
  prepare_output(bgr, height, width, CV_8UC3);
  // STOPONWARNING: libjpeg "recovers" from a truncated file by painting grey; we want to
  // know and drop the frame. FASTDCT: the integer IDCT is ~10% faster and its error is far
  // below a webcam's compression noise.
  const int flags = TJFLAG_STOPONWARNING | TJFLAG_FASTDCT;
  if (tjDecompress2(h, data, static_cast<unsigned long>(size), bgr.data, width,
                    static_cast<int>(bgr.step[0]), height, TJPF_BGR, flags) != 0)
    return failed(Refusal::kCorrupt, tjGetErrorCode(h) == TJERR_WARNING
                                         ? "corrupt or truncated JPEG data"
                                         : "undecodable JPEG data");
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
