#include "capture/playback_source.h"

#include <thread>

namespace headcast::capture {
namespace {

class SteadyPacingClock : public PacingClock {
 public:
  time_point now() override { return std::chrono::steady_clock::now(); }
  void sleep_until(time_point t) override { std::this_thread::sleep_until(t); }
};

}  // namespace

std::shared_ptr<PacingClock> steady_pacing_clock() {
  static const std::shared_ptr<PacingClock> clock = std::make_shared<SteadyPacingClock>();
  return clock;
}

PlaybackSource::PlaybackSource(std::unique_ptr<FrameReader> reader, PlaybackOptions options,
                               std::shared_ptr<PacingClock> clock)
    : reader_(std::move(reader)),
      options_(options),
      clock_(std::move(clock)),
      fps_(reader_->fps()),
      period_(std::chrono::nanoseconds(static_cast<int64_t>(1e9 / fps_))),
      gap_frames_(options.loop ? static_cast<uint64_t>(options.loop_gap_s * fps_ + 0.5) : 0) {}

bool PlaybackSource::finished() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return finished_;
}

std::string PlaybackSource::describe() const {
  std::string s = reader_->describe();
  s += options_.realtime ? ", real time" : ", as fast as read";
  if (options_.loop) s += ", looping";
  if (gap_frames_ > 0) s += " with " + std::to_string(gap_frames_) + " empty frames between passes";
  if (finished()) s += ", finished";
  return s;
}

PlaybackSource::Clock::time_point PlaybackSource::due(uint64_t index) const {
  return start_ + period_ * static_cast<int64_t>(index);
}

bool PlaybackSource::advance() {
  current_is_gap_ = false;
  if (gap_left_ > 0) {
    --gap_left_;
    current_is_gap_ = true;
    return true;
  }
  if (!rewind_pending_ && reader_->grab()) return true;
  // A clip that yields nothing after a rewind would otherwise loop forever.
  if (!options_.loop || index_ == clip_start_) return false;
  if (gap_frames_ > 0 && !rewind_pending_) {
    gap_left_ = gap_frames_ - 1;
    current_is_gap_ = true;
    rewind_pending_ = true;
    return true;
  }
  rewind_pending_ = false;
  if (!reader_->rewind()) return false;
  clip_start_ = index_;
  return reader_->grab();
}

bool PlaybackSource::decode_next(bool skip_only) {
  if (!advance()) {
    std::lock_guard<std::mutex> lock(mutex_);
    finished_ = true;
    return false;
  }
  const uint64_t index = index_++;
  if (skip_only) return true;
  cv::Mat bgr;
  if (current_is_gap_) {
    if (frame_size_.empty()) return false;                     // nothing was decoded yet to match
    bgr = cv::Mat(frame_size_, CV_8UC3, cv::Scalar(0, 0, 0));  // fresh: consumers may keep frames
  } else if (!reader_->retrieve(bgr) || bgr.empty()) {
    stats_.corrupt++;
    return false;
  } else {
    frame_size_ = bgr.size();
  }
  pending_ = bgr;
  pending_index_ = index;
  has_pending_ = true;
  return true;
}

bool PlaybackSource::read(Frame& out, std::chrono::milliseconds timeout) {
  const auto deadline = clock_->now() + timeout;
  if (finished()) return false;
  if (!started_) {
    // The virtual camera's clock starts at the first read, not at open: time spent
    // setting up the pipeline should not eat the start of the clip.
    started_ = true;
    start_ = clock_->now();
  }
  for (;;) {
    if (options_.realtime) {
      // Like a live camera: frames whose successor is already due are gone.
      const auto elapsed = clock_->now() - start_;
      const uint64_t newest_due = static_cast<uint64_t>(elapsed / period_);
      if (has_pending_ && pending_index_ < newest_due) {
        has_pending_ = false;
        stats_.dropped_stale++;
      }
      while (!has_pending_ && index_ < newest_due) {
        if (!decode_next(/*skip_only=*/true)) return false;  // the end, during the skip
        stats_.dropped_stale++;
      }
    }
    if (!has_pending_ && !decode_next(/*skip_only=*/false)) {
      if (finished()) return false;
      if (clock_->now() >= deadline) {
        stats_.timeouts++;
        return false;
      }
      continue;  // an unreadable frame: try the next one
    }
    if (options_.realtime) {
      const auto t = due(pending_index_);
      if (t > deadline) {
        clock_->sleep_until(deadline);  // keep the decoded frame for next time
        stats_.timeouts++;
        return false;
      }
      clock_->sleep_until(t);
    }
    out.bgr = pending_;
    pending_.release();
    has_pending_ = false;
    out.sequence = pending_index_;
    out.timestamp_us = static_cast<int64_t>(static_cast<double>(pending_index_) * 1e6 / fps_);
    stats_.delivered++;
    return true;
  }
}

}  // namespace headcast::capture
