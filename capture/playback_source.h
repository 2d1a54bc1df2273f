#pragma once
// Recorded media played as a virtual camera: a video file (file:) or a folder of stills
// (images:). The reader supplies frames in order; PlaybackSource adds the camera-like
// behaviour: pacing against a steady clock at the media's frame rate, skipping frames the
// consumer was too slow for (so read() returns the newest, like a live camera), looping,
// and media-time timestamps that keep increasing across loops. With a loop gap, each loop
// is followed by that many seconds of black frames (an empty room): a face tracker sees the
// person leave between passes, as a kiosk camera would.
#include <chrono>
#include <memory>
#include <mutex>
#include <string>

#include "capture/frame_source.h"
#include "capture/stats_counter.h"

namespace headcast::capture {

// Sequential access to recorded frames.
class FrameReader {
 public:
  virtual ~FrameReader() = default;
  // Moves to the next frame without decoding it fully (used to skip). False at the end.
  virtual bool grab() = 0;
  // Decodes the frame grab() moved to. False if that frame is unreadable.
  virtual bool retrieve(cv::Mat& bgr) = 0;
  // Back to the first frame. False if the media cannot be restarted.
  virtual bool rewind() = 0;
  virtual double fps() const = 0;  // > 0
  virtual std::string describe() const = 0;
};

// The clock PlaybackSource paces against: the steady clock in the product; tests inject a
// manual one, so that pacing is checked against exact times instead of a loaded
// machine's wall clock.
class PacingClock {
 public:
  using time_point = std::chrono::steady_clock::time_point;
  virtual ~PacingClock() = default;
  virtual time_point now() = 0;
  virtual void sleep_until(time_point t) = 0;
};

// std::chrono::steady_clock and std::this_thread::sleep_until.
std::shared_ptr<PacingClock> steady_pacing_clock();

struct PlaybackOptions {
  bool realtime = true;  // pace at fps; false: every frame, as fast as read() is called
  bool loop = false;
  double loop_gap_s = 0;  // with loop: black frames for this long after each pass
};

class PlaybackSource : public FrameSource {
 public:
  PlaybackSource(std::unique_ptr<FrameReader> reader, PlaybackOptions options,
                 std::shared_ptr<PacingClock> clock = steady_pacing_clock());

  bool read(Frame& out, std::chrono::milliseconds timeout) override;
  bool finished() const override;
  SourceStats stats() const override { return stats_.snapshot(); }
  std::string describe() const override;

 private:
  using Clock = std::chrono::steady_clock;  // its time_point and durations; now() is clock_'s
  bool decode_next(bool skip_only);  // advances index_; fills pending_ unless skip_only
  bool advance();                    // grab() with looping and gaps; false at the final end
  Clock::time_point due(uint64_t index) const;

  std::unique_ptr<FrameReader> reader_;
  PlaybackOptions options_;
  std::shared_ptr<PacingClock> clock_;
  double fps_;
  std::chrono::nanoseconds period_;
  bool started_ = false;
  Clock::time_point start_{};
  uint64_t index_ = 0;        // timeline index of the next frame the reader will give
  uint64_t clip_start_ = 0;   // timeline index of the current loop's first frame
  bool has_pending_ = false;  // a decoded frame waiting for its presentation time
  uint64_t pending_index_ = 0;
  cv::Mat pending_;
  uint64_t gap_frames_ = 0;      // frames of black after each pass
  uint64_t gap_left_ = 0;        // of the current gap, after the current frame
  bool current_is_gap_ = false;  // advance() moved to a gap frame
  bool rewind_pending_ = false;  // the gap ends with a rewind
  cv::Size frame_size_;          // of the clip's frames: the gap's frames match it
  bool finished_ = false;
  StatsCounter stats_;
  mutable std::mutex mutex_;  // finished()/describe() may be called from other threads
};

}  // namespace headcast::capture
