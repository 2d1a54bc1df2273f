#include "capture/stream_source.h"

#include <opencv2/videoio.hpp>

namespace headcast::capture {
namespace {

int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Credentials in a URL (rtsp://user:password@cam/) must not reach logs.
std::string redact(const std::string& url) {
  const size_t scheme_end = url.find("://");
  const size_t at = url.find('@');
  const size_t slash = url.find('/', scheme_end == std::string::npos ? 0 : scheme_end + 3);
  if (scheme_end == std::string::npos || at == std::string::npos || (slash != std::string::npos && at > slash))
    return url;
  return url.substr(0, scheme_end + 3) + "***@" + url.substr(at + 1);
}

}  // namespace

StreamSource::StreamSource(StreamOptions options) : options_(std::move(options)) {
  error_ = "connecting";
  worker_ = std::thread([this] { run(); });
}

StreamSource::~StreamSource() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  worker_.join();  // at most read_timeout: FFmpeg's interrupt callback enforces it
}

std::string StreamSource::describe() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string s = redact(options_.url);
  if (!format_.empty()) s += " (" + format_ + ")";
  if (!error_.empty()) s += " (not streaming: " + error_ + ")";
  return s;
}

std::string StreamSource::last_error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

void StreamSource::set_error(const std::string& e) {
  std::lock_guard<std::mutex> lock(mutex_);
  error_ = e;
}

bool StreamSource::sleep_for(std::chrono::milliseconds d) {
  std::unique_lock<std::mutex> lock(mutex_);
  return !cv_.wait_for(lock, d, [this] { return stop_; });
}

void StreamSource::publish(cv::Mat bgr) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (latest_sequence_ > taken_) stats_.dropped_stale++;  // the previous one was never read
  latest_ = std::move(bgr);
  latest_timestamp_us_ = std::max(now_us(), latest_timestamp_us_ + 1);
  ++latest_sequence_;
  error_.clear();
  cv_.notify_all();
}

void StreamSource::run() {
  Backoff backoff(options_.backoff_initial, options_.backoff_max);
  bool ever_connected = false;
  const std::vector<int> params = {cv::CAP_PROP_OPEN_TIMEOUT_MSEC, static_cast<int>(options_.open_timeout.count()),
                                   cv::CAP_PROP_READ_TIMEOUT_MSEC, static_cast<int>(options_.read_timeout.count())};
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_) return;
    }
    cv::VideoCapture capture;
    if (!capture.open(options_.url, cv::CAP_FFMPEG, params)) {
      set_error("cannot connect to " + redact(options_.url) + " (retrying)");
      if (!sleep_for(backoff.next())) return;
      continue;
    }
    if (ever_connected) stats_.reconnects++;
    ever_connected = true;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      format_ = std::to_string(static_cast<int>(capture.get(cv::CAP_PROP_FRAME_WIDTH))) + "x" +
                std::to_string(static_cast<int>(capture.get(cv::CAP_PROP_FRAME_HEIGHT)));
    }
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (stop_) return;
      }
      cv::Mat bgr;  // a fresh matrix per frame: the previous one may still be in a consumer's hands
      if (!capture.read(bgr) || bgr.empty()) break;
      std::string why;
      if (const Refusal r = check_frame_size(bgr.cols, bgr.rows, options_.limits, &why);
          r != Refusal::kNone) {
        process_decode_counts().count(r);
        stats_.corrupt++;
        continue;  // FFmpeg has decoded it already; the tracker must still never see it
      }
      publish(std::move(bgr));
      backoff.reset();
    }
    set_error("the stream from " + redact(options_.url) + " dropped (reconnecting)");
    if (!sleep_for(backoff.next())) return;
  }
}

bool StreamSource::read(Frame& out, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!cv_.wait_for(lock, timeout, [this] { return latest_sequence_ > taken_; })) {
    stats_.timeouts++;
    return false;
  }
  taken_ = latest_sequence_;
  out.bgr = latest_;
  out.sequence = latest_sequence_ - 1;
  out.timestamp_us = latest_timestamp_us_;
  stats_.delivered++;
  return true;
}

}  // namespace headcast::capture
