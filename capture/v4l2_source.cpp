#include "capture/v4l2_source.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <thread>

#include "capture/source_uri.h"
#include "core/common/error.h"

namespace headcast::capture {
namespace {

int ms_until(std::chrono::steady_clock::time_point t) {
  // Rounded up: rounding down would wake poll() just before the deadline and spin.
  const auto d = std::chrono::ceil<std::chrono::milliseconds>(t - std::chrono::steady_clock::now());
  return static_cast<int>(std::max<int64_t>(0, d.count()));
}

int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

V4l2Options v4l2_options_from_uri(const SourceUri& uri) {
  UriParams p(uri);
  V4l2Options o;
  o.request.path = uri.target;
  o.request.width = p.get_int("width", 640, 16, 16384);
  o.request.height = p.get_int("height", 480, 16, 16384);
  o.request.fps = p.get_int("fps", 30, 1, 1000);
  o.request.format = p.get_choice("format", "mjpeg", {"mjpeg", "yuyv"}) == "yuyv" ? PixelFormat::Yuyv
                                                                               : PixelFormat::Mjpeg;
  p.finish();
  return o;
}

V4l2Source::V4l2Source(V4l2Options options, const V4l2Syscalls& sys)
    : options_(std::move(options)), sys_(sys), backoff_(options_.backoff_initial, options_.backoff_max) {
  V4l2Failure failure;
  device_ = V4l2Device::open(options_.request, sys_, failure);
  if (!device_ && failure.permanent) throw Error("Cannot use camera " + failure.message + ".");
  if (device_) {
    ever_opened_ = true;
    last_frame_ = Clock::now();
    set_state("");
  } else {
    // Absent for now (not plugged in yet, busy): read() keeps trying.
    next_attempt_ = Clock::now() + backoff_.next();
    set_state(failure.message + " (retrying)");
  }
}

V4l2Source::~V4l2Source() = default;

void V4l2Source::set_state(const std::string& error) {
  std::string text = "v4l2:" + options_.request.path;
  if (device_) {
    const V4l2Format& f = device_->format();
    char buf[160];
    std::snprintf(buf, sizeof buf, " (%s) %s %dx%d @%.3g fps, %d buffers", f.card.c_str(),
                  f.format == PixelFormat::Mjpeg ? "MJPEG" : "YUYV", f.width, f.height, f.fps,
                  device_->buffer_count());
    text += buf;
  } else {
    text += " (not streaming: " + error + ")";
  }
  std::lock_guard<std::mutex> lock(state_mutex_);
  state_text_ = text;
  error_text_ = error;
}

std::string V4l2Source::describe() const {
  std::lock_guard<std::mutex> lock(state_mutex_);
  return state_text_;
}

std::string V4l2Source::last_error() const {
  std::lock_guard<std::mutex> lock(state_mutex_);
  return error_text_;
}

bool V4l2Source::try_open() {
  V4l2Failure failure;
  device_ = V4l2Device::open(options_.request, sys_, failure);
  if (!device_) {
    next_attempt_ = Clock::now() + backoff_.next();
    set_state(failure.message + (failure.permanent ? "" : " (retrying)"));
    return false;
  }
  if (ever_opened_) stats_.reconnects++;
  ever_opened_ = true;
  last_frame_ = Clock::now();
  // The driver restarts its frame counter at STREAMON; continue ours after the last one.
  sequence_base_ = delivered_any_ ? last_sequence_ + 1 : 0;
  have_raw_sequence_ = false;
  set_state("");
  return true;
}

bool V4l2Source::reopen_before(Clock::time_point deadline) {
  for (;;) {
    const auto now = Clock::now();
    if (now >= next_attempt_ && try_open()) return true;
    if (next_attempt_ >= deadline) {
      std::this_thread::sleep_until(deadline);
      return false;
    }
    std::this_thread::sleep_until(next_attempt_);
  }
}

void V4l2Source::lose(const V4l2Failure& failure) {
  device_.reset();  // STREAMOFF, munmap, close
  next_attempt_ = Clock::now() + backoff_.next();
  set_state(failure.message + " (reconnecting)");
}

// Called when every queued buffer was full: the driver had nowhere to put newer frames and
// dropped them, so `held` may be old. Wait briefly for the next frame and prefer it.
bool V4l2Source::take_fresher(V4l2Device::Filled& held, Clock::time_point deadline) {
  const double fps = device_->format().fps > 0 ? device_->format().fps : options_.request.fps;
  const auto patience = std::chrono::milliseconds(static_cast<int>(2000.0 / fps) + 5);
  V4l2Failure failure;
  const auto w = device_->wait(std::min(ms_until(deadline), static_cast<int>(patience.count())), failure);
  if (w == V4l2Device::Wait::Lost) {
    lose(failure);
    return false;
  }
  if (w == V4l2Device::Wait::Timeout) return true;  // nothing newer exists: `held` is the newest
  V4l2Device::Filled fresh;
  V4l2Device::Drained drained;
  if (!device_->dequeue_newest(fresh, drained, failure)) {
    lose(failure);
    return false;
  }
  if (drained.count == 0) return true;
  if (!device_->requeue(held.index, failure)) {
    lose(failure);
    return false;
  }
  stats_.dropped_stale += static_cast<uint64_t>(drained.count);  // `held` plus any skipped
  held = fresh;
  return true;
}

bool V4l2Source::decode(const V4l2Device::Filled& b, Frame& out) {
  if (b.error_flag || b.bytes == 0) return false;
  const V4l2Format& f = device_->format();
  if (f.format == PixelFormat::Mjpeg) {
    // A frame far larger than what the driver negotiated is refused before allocation.
    DecodeLimits limits = options_.decode;
    limits.expected_width = f.width;
    limits.expected_height = f.height;
    jpeg_.set_limits(limits);
    return jpeg_.decode(b.data, b.bytes, out.bgr);
  }
  return decode_yuyv(b.data, b.bytes, f.width, f.height, f.stride, out.bgr);
}

bool V4l2Source::read(Frame& out, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    if (!device_ && !reopen_before(deadline)) {
      stats_.timeouts++;
      return false;
    }
    V4l2Failure failure;
    const auto w = device_->wait(ms_until(deadline), failure);
    if (w == V4l2Device::Wait::Lost) {
      lose(failure);
      continue;  // reopen_before() decides whether time is left to try
    }
    if (w == V4l2Device::Wait::Timeout) {
      if (Clock::now() >= deadline) {
        if (Clock::now() - last_frame_ > options_.stall_timeout) {
          errno = ETIMEDOUT;
          failure.err = ETIMEDOUT;
          failure.message = options_.request.path + ": no frame for " +
                            std::to_string(options_.stall_timeout.count()) + " ms";
          lose(failure);
        }
        stats_.timeouts++;
        return false;
      }
      continue;  // EINTR: wait again for what is left
    }
    V4l2Device::Filled buffer;
    V4l2Device::Drained drained;
    if (!device_->dequeue_newest(buffer, drained, failure)) {
      lose(failure);
      continue;
    }
    if (drained.count == 0) continue;  // woken without a frame
    last_frame_ = Clock::now();
    stats_.dropped_stale += static_cast<uint64_t>(drained.count - 1);
    if (drained.emptied_queue && device_->buffer_count() > 1 && !take_fresher(buffer, deadline)) continue;

    const bool ok = decode(buffer, out);
    const uint32_t raw = buffer.sequence;
    const int64_t stamp = buffer.timestamp_us >= 0 ? buffer.timestamp_us : now_us();
    if (!device_->requeue(buffer.index, failure)) lose(failure);  // the decoded frame is still good
    if (!ok) {
      stats_.corrupt++;
      continue;
    }
    if (have_raw_sequence_ && raw < last_raw_sequence_) sequence_base_ += uint64_t{1} << 32;
    have_raw_sequence_ = true;
    last_raw_sequence_ = raw;
    uint64_t seq = sequence_base_ + raw;
    if (delivered_any_ && seq <= last_sequence_) seq = last_sequence_ + 1;
    int64_t ts = stamp;
    if (delivered_any_ && ts <= last_timestamp_us_) ts = last_timestamp_us_ + 1;
    out.sequence = last_sequence_ = seq;
    out.timestamp_us = last_timestamp_us_ = ts;
    delivered_any_ = true;
    backoff_.reset();
    stats_.delivered++;
    return true;
  }
}

}  // namespace headcast::capture
