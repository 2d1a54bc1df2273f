#pragma once
// A network camera (http:// MJPEG as phone camera apps serve it, rtsp://) read through
// OpenCV's FFmpeg backend. A worker thread reads continuously and keeps only the newest
// decoded frame: network streams buffer, and a consumer slower than the camera would
// otherwise fall ever further behind. A dropped connection is re-opened with back-off.
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "capture/backoff.h"
#include "capture/frame_decode.h"
#include "capture/frame_source.h"
#include "capture/stats_counter.h"

namespace headcast::capture {

struct StreamOptions {
  std::string url;
  std::chrono::milliseconds open_timeout{5000};
  // A connection that delivers nothing for this long counts as dropped.
  std::chrono::milliseconds read_timeout{3000};
  std::chrono::milliseconds backoff_initial{100};
  std::chrono::milliseconds backoff_max{2000};
  DecodeLimits limits;  // FFmpeg decodes; frames over the limit are dropped as corrupt
};

class StreamSource : public FrameSource {
 public:
  // Returns at once; connecting happens on the worker thread (read() returns false until
  // the first frame arrives, and last_error() says why).
  explicit StreamSource(StreamOptions options);
  ~StreamSource() override;

  bool read(Frame& out, std::chrono::milliseconds timeout) override;
  bool finished() const override { return false; }
  SourceStats stats() const override { return stats_.snapshot(); }
  std::string describe() const override;
  std::string last_error() const override;

 private:
  void run();
  void publish(cv::Mat bgr);
  bool sleep_for(std::chrono::milliseconds d);  // false when stopping
  void set_error(const std::string& e);

  StreamOptions options_;
  StatsCounter stats_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  cv::Mat latest_;
  uint64_t latest_sequence_ = 0;  // frames received so far (the newest one's number + 1)
  uint64_t taken_ = 0;            // latest_sequence_ when read() last took a frame
  int64_t latest_timestamp_us_ = 0;
  std::string error_, format_;
  std::thread worker_;
};

}  // namespace headcast::capture
