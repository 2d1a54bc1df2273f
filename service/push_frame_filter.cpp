#include "service/push_frame_filter.h"

#include <grpcpp/support/status_code_enum.h>

#include <algorithm>

namespace headcast::service {

PushFrameFilter::PushFrameFilter(PushFrameLimits limits, capture::DecodeCounts* counts)
    : limits_(limits),
      decoder_(limits.decode, counts),
      burst_(push_burst_frames(limits.max_fps)),
      tokens_(burst_) {
  decoder_.set_logging(false);  // the service logs refusals, rate-limited across streams
}

bool PushFrameFilter::check(const v1::PushedFrame& frame, Clock::time_point now,
                            capture::Frame& out, v1::FrameAck& ack) {
  ack.set_sequence(frame.sequence());
  decoder_refusal_ = capture::Refusal::kNone;
  const std::string& jpeg = frame.jpeg();
  if (jpeg.size() > limits_.max_frame_bytes) {
    ack.set_code(grpc::StatusCode::RESOURCE_EXHAUSTED);
    ack.set_message("frame of " + std::to_string(jpeg.size()) + " bytes is over the limit of " +
                    std::to_string(limits_.max_frame_bytes));
    return false;
  }
  if (started_) {
    const double elapsed = std::chrono::duration<double>(now - refilled_).count();
    tokens_ = std::min(burst_, tokens_ + std::max(0.0, elapsed) * limits_.max_fps);
  }
  started_ = true;
  refilled_ = now;
  if (tokens_ < 1.0) {
    ack.set_code(grpc::StatusCode::RESOURCE_EXHAUSTED);
    ack.set_message("frame dropped: over the rate limit of " + std::to_string(limits_.max_fps) +
                    " fps");
    return false;
  }
  cv::Mat bgr;
  std::string why;
  if (!decoder_.decode(reinterpret_cast<const uint8_t*>(jpeg.data()), jpeg.size(), bgr, &why)) {
    decoder_refusal_ = decoder_.last_refusal();
    const bool too_big = decoder_refusal_ == capture::Refusal::kTooLarge ||
                         decoder_refusal_ == capture::Refusal::kLargerThanCamera;
    ack.set_code(too_big ? grpc::StatusCode::RESOURCE_EXHAUSTED
                         : grpc::StatusCode::INVALID_ARGUMENT);
    ack.set_message(std::string(too_big ? "" : "not a decodable JPEG: ") + why);
    return false;
  }
  tokens_ -= 1.0;  // only an accepted frame spends one: refusals do not slow a client down
  out.bgr = bgr;
  out.timestamp_us =
      frame.timestamp_us() != 0
          ? frame.timestamp_us()
          : std::chrono::duration_cast<std::chrono::microseconds>(now.time_since_epoch()).count();
  out.sequence = frame.sequence();
  ack.set_code(grpc::StatusCode::OK);
  return true;
}

}  // namespace headcast::service
