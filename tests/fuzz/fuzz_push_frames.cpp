// libFuzzer: PushFrames message handling (service/push_frame_filter.h). The input is a
// serialized headcast.v1.PushedFrame, as it arrives off the wire; each must get an ack
// with its sequence and a code, and be accepted only as a decoded frame within limits.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "capture/capture_log.h"
#include "service/push_frame_filter.h"

namespace {
void quiet(headcast::capture::CaptureLogLevel, const std::string&) {}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace headcast;
  static bool init = (capture::set_capture_log_sink(&quiet), true);
  (void)init;
  v1::PushedFrame frame;
  if (!frame.ParseFromArray(data, static_cast<int>(size))) return 0;  // gRPC drops these itself
  service::PushFrameLimits limits;
  limits.max_frame_bytes = 64 * 1024;
  limits.max_fps = 1e9;
  limits.decode.max_pixels = 1024 * 1024;
  static capture::DecodeCounts counts;
  service::PushFrameFilter filter(limits, &counts);
  capture::Frame out;
  v1::FrameAck ack;
  const bool ok = filter.check(frame, std::chrono::steady_clock::now(), out, ack);
  if (ack.sequence() != frame.sequence()) std::abort();
  if (ok != (ack.code() == 0)) std::abort();
  if (ok && (out.bgr.empty() || uint64_t(out.bgr.total()) > limits.decode.max_pixels)) std::abort();
  if (!ok && ack.message().empty()) std::abort();
  return 0;
}
