#pragma once
// The one frame decoder of every way in (V4L2 MJPEG, JPEG stills, PushFrames): raw bytes
// to BGR images. It reads the JPEG header first and refuses a frame above the pixel limit
// BEFORE it allocates anything (a 156-byte JPEG may declare 40000x40000 pixels: 4.8 GB of
// BGR), and it refuses corrupt input instead of delivering it: a half-decoded JPEG (grey
// bottom half) is worse for a face tracker than a missing frame. Every refusal is counted
// by reason and logged through capture_log.h (rate-limited per reason).
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "capture/capture_log.h"

namespace headcast::capture {

// Makes `out` a rows x cols matrix of `type`, reusing its memory only when nobody else
// holds a reference to it: a caller that kept the previous frame must not see it change.
void prepare_output(cv::Mat& out, int rows, int cols, int type);

// Why a frame was refused. The names (refusal_name) are the metric labels.
enum class Refusal : int {
  kNone = 0,
  kNotJpeg,           // no start-of-image marker
  kBadHeader,         // the header cannot be parsed
  kTooLarge,          // over DecodeLimits::max_pixels (or a side over max_side)
  kLargerThanCamera,  // far larger than the camera's configured size
  kCorrupt,           // truncated or corrupt data (any libjpeg warning or error)
  kDecoderUnavailable,
};
constexpr int kNumRefusals = 7;
const char* refusal_name(Refusal r);  // "not_jpeg", "too_large", ...

struct DecodeLimits {
  uint64_t max_pixels = uint64_t{4096} * 4096;
  int max_side = 16384;  // also bounds thin frames (40000 x 1) the pixel count lets through
  // The camera's configured size (0: none). A frame with a side more than
  // `max_oversize` times the configured one is refused: a camera never does that, an
  // attacker does.
  int expected_width = 0, expected_height = 0;
  double max_oversize = 2.0;
};

// Refusals by reason. Atomics: decoders on several threads count into one.
struct DecodeCounts {
  std::array<std::atomic<uint64_t>, kNumRefusals> refused{};
  void count(Refusal r) { refused[static_cast<int>(r)].fetch_add(1, std::memory_order_relaxed); }
  uint64_t of(Refusal r) const {
    return refused[static_cast<int>(r)].load(std::memory_order_relaxed);
  }
  uint64_t total() const;
};

// The process-wide counts every decoder adds to unless it is given its own.
DecodeCounts& process_decode_counts();

// Checks a declared size against the limits: kNone, kTooLarge or kLargerThanCamera, with
// the reason in `why`.
Refusal check_frame_size(int width, int height, const DecodeLimits& limits, std::string* why);

// One libjpeg-turbo decompressor, reused for every frame (creating one per frame costs
// more than decoding a small frame). Not thread-safe: one per source or stream.
class JpegDecoder {
 public:
  explicit JpegDecoder(DecodeLimits limits = {}, DecodeCounts* counts = &process_decode_counts());
  ~JpegDecoder();
  JpegDecoder(const JpegDecoder&) = delete;
  JpegDecoder& operator=(const JpegDecoder&) = delete;

  // Decodes a whole JPEG into BGR. Returns false, with the reason in `why` (if given), for
  // an unreadable header, a frame over the limits (refused before any allocation) or any
  // libjpeg warning (truncated data, corrupt entropy code). The reason is then in
  // last_refusal(), counted, and logged (first of each reason at once, then rate-limited).
  bool decode(const uint8_t* data, size_t size, cv::Mat& bgr, std::string* why = nullptr);
  Refusal last_refusal() const { return last_; }

  void set_limits(const DecodeLimits& limits) { limits_ = limits; }
  const DecodeLimits& limits() const { return limits_; }
  // Off: refusals are counted but not logged (a caller that logs them itself).
  void set_logging(bool on) { logging_ = on; }

 private:
  bool refuse(Refusal r, const std::string& reason, std::string* why);

  void* handle_;  // tjhandle; void* keeps turbojpeg.h out of this header
  DecodeLimits limits_;
  DecodeCounts* counts_;
  Refusal last_ = Refusal::kNone;
  bool logging_ = true;
  std::array<RateLimitedLog, kNumRefusals> log_limits_;  // one per reason
};

// Converts packed YUYV (4:2:2, `stride` bytes per row) to BGR. Returns false when `size`
// is too small for width x height (a short buffer from the driver).
bool decode_yuyv(const uint8_t* data, size_t size, int width, int height, int stride,
                 cv::Mat& bgr);

}  // namespace headcast::capture
