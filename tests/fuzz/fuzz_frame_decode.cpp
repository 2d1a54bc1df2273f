// libFuzzer: the frame decoder of every way in (capture/frame_decode.h). Any input must
// end in a decoded frame within the limits or a refusal with a reason; never a crash, an
// out-of-bounds access or an allocation beyond the pixel limit.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "capture/capture_log.h"
#include "capture/frame_decode.h"

namespace {
void quiet(headcast::capture::CaptureLogLevel, const std::string&) {}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace headcast::capture;
  static bool init = (set_capture_log_sink(&quiet), true);
  (void)init;
  static DecodeCounts counts;
  DecodeLimits limits;
  limits.max_pixels = 1024 * 1024;  // keeps each run small; the limit logic is what is fuzzed
  static JpegDecoder decoder(limits, &counts);
  cv::Mat bgr;
  std::string why;
  if (decoder.decode(data, size, bgr, &why)) {
    if (bgr.empty() || uint64_t(bgr.cols) * uint64_t(bgr.rows) > limits.max_pixels) std::abort();
  } else if (why.empty() || decoder.last_refusal() == Refusal::kNone) {
    std::abort();  // every refusal says why
  }
  return 0;
}
