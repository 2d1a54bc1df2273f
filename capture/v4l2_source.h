#pragma once
// A V4L2 camera as a FrameSource: always the newest frame, corrupt frames dropped, and a
// lost device (unplugged, driver error, stalled stream) closed and reopened with back-off
// until it comes back. Runs on the caller's thread: read() does the polling.
#include <chrono>
#include <memory>
#include <mutex>
#include <string>

#include "capture/backoff.h"
#include "capture/frame_decode.h"
#include "capture/frame_source.h"
#include "capture/stats_counter.h"
#include "capture/v4l2_device.h"
#include "capture/v4l2_syscalls.h"

namespace headcast::capture {

struct SourceUri;

struct V4l2Options {
  V4l2Request request;
  // No frame for this long while streaming means the device hung: reopen it.
  std::chrono::milliseconds stall_timeout{3000};
  std::chrono::milliseconds backoff_initial{100};
  std::chrono::milliseconds backoff_max{2000};
  // MJPEG frames: the pixel limit (the expected size is the negotiated format's).
  DecodeLimits decode;
};

// Reads width, height, fps and format from a v4l2: URI (throws headcast::Error).
V4l2Options v4l2_options_from_uri(const SourceUri& uri);

class V4l2Source : public FrameSource {
 public:
  // Throws headcast::Error when the device can never work (not a capture device, no
  // usable format, permission denied). A missing device is retried on each read().
  explicit V4l2Source(V4l2Options options, const V4l2Syscalls& sys = libc_v4l2_syscalls());
  ~V4l2Source() override;

  bool read(Frame& out, std::chrono::milliseconds timeout) override;
  bool finished() const override { return false; }
  SourceStats stats() const override { return stats_.snapshot(); }
  std::string describe() const override;
  std::string last_error() const override;

 private:
  using Clock = std::chrono::steady_clock;
  bool try_open();                                   // one attempt, no waiting
  bool reopen_before(Clock::time_point deadline);    // retries as back-off allows
  void lose(const V4l2Failure& failure);
  bool take_fresher(V4l2Device::Filled& held, Clock::time_point deadline);
  bool decode(const V4l2Device::Filled& buffer, Frame& out);
  void set_state(const std::string& error);

  V4l2Options options_;
  const V4l2Syscalls& sys_;
  std::unique_ptr<V4l2Device> device_;
  JpegDecoder jpeg_;
  Backoff backoff_;
  Clock::time_point next_attempt_{};
  Clock::time_point last_frame_{};
  bool ever_opened_ = false;
  // 64-bit, gap-preserving frame numbers across 32-bit wrap and reconnects.
  uint64_t sequence_base_ = 0;
  uint32_t last_raw_sequence_ = 0;
  bool have_raw_sequence_ = false;
  uint64_t last_sequence_ = 0;
  bool delivered_any_ = false;
  int64_t last_timestamp_us_ = 0;
  StatsCounter stats_;
  mutable std::mutex state_mutex_;  // describe() and last_error() may come from other threads
  std::string state_text_, error_text_;
};

}  // namespace headcast::capture
