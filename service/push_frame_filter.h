#pragma once
// What PushFrames does with each message, without the gRPC stream around it (so a fuzzer
// can drive it): the byte limit, the rate limit, then the frame decoder of every way in
// (capture/frame_decode.h). Each verdict is a FrameAck: OK, RESOURCE_EXHAUSTED (too many
// bytes, too many pixels, too fast) or INVALID_ARGUMENT (not a decodable JPEG).
#include <chrono>
#include <cstddef>
#include <string>

#include "capture/frame_decode.h"
#include "capture/frame_source.h"
#include "headcast/v1/headcast.pb.h"
#include "service/defaults.h"

namespace headcast::service {

struct PushFrameLimits {
  size_t max_frame_bytes = kDefaultMaxPushFrameBytes;
  double max_fps = 60;
  capture::DecodeLimits decode;
};

// The rate limit is a token bucket: max_fps on average, with room for a quarter second's
// worth of frames at once (at least 2). The rate is measured when the handler reads a
// frame, not when it arrived: a handler that a loaded machine stalls for a moment reads
// the frames queued meanwhile back to back, and a phone that sends below the limit must not
// be refused for that (nor for frames that bunch up on the network). A client that sends
// faster than the limit for longer than the burst is refused.
inline double push_burst_frames(double max_fps) { return max_fps * 0.25 > 2.0 ? max_fps * 0.25 : 2.0; }

class PushFrameFilter {
 public:
  using Clock = std::chrono::steady_clock;
  PushFrameFilter(PushFrameLimits limits, capture::DecodeCounts* counts);

  // Fills `ack`; true (and `out` holds the decoded frame) when the frame is accepted.
  bool check(const v1::PushedFrame& frame, Clock::time_point now, capture::Frame& out,
             v1::FrameAck& ack);
  // Why the decoder refused the last frame it refused (kNone: refused before decoding).
  capture::Refusal decoder_refusal() const { return decoder_refusal_; }

 private:
  PushFrameLimits limits_;
  capture::JpegDecoder decoder_;
  double burst_;                      // push_burst_frames(max_fps)
  double tokens_;                     // frames that may be accepted now
  Clock::time_point refilled_{};      // when tokens_ was last brought up to date
  bool started_ = false;
  capture::Refusal decoder_refusal_ = capture::Refusal::kNone;
};

}  // namespace headcast::service
