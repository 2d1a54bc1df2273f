#pragma once
// The one thing capture/ offers the rest of headcast: frames from a camera-like source
// chosen by a URI string. capture/ knows nothing about faces; it only delivers frames.
//
// URIs (see source_uri.h for the exact grammar):
//   v4l2:/dev/video0?width=1280&height=720&fps=30&format=mjpeg|yuyv
//   http://phone:8080/video            MJPEG over HTTP (multipart/x-mixed-replace)
//   rtsp://camera/stream               via OpenCV's FFmpeg backend
//   file:clip.mp4?realtime=1&loop=1    a recorded video played as a virtual camera
//   images:DIR?fps=N&loop=1            stills in name order
//   clip.mp4                           a plain path means file:
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "capture/frame_decode.h"

namespace headcast::capture {

struct Frame {
  cv::Mat bgr;           // 8-bit, 3 channels
  int64_t timestamp_us;  // source clock (device or media time), monotonic
  uint64_t sequence;     // the source's frame number; gaps mean frames the source dropped
};

struct SourceStats {
  uint64_t delivered = 0;      // frames returned by read()
  uint64_t dropped_stale = 0;  // frames skipped because a newer one was available
  uint64_t corrupt = 0;        // frames that could not be decoded (never delivered)
  uint64_t reconnects = 0;     // times a lost device or stream was re-established
  uint64_t timeouts = 0;       // read() calls that ran out of time without a frame
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Waits up to `timeout` for the NEWEST frame (never a stale queued one). Returns false
  // on timeout or end of stream (see finished()).
  virtual bool read(Frame& out, std::chrono::milliseconds timeout) = 0;
  // True once a file without loop reached its end; live sources never finish.
  virtual bool finished() const = 0;
  virtual SourceStats stats() const = 0;
  // One line for logs: what the source is, what it negotiated and its state.
  virtual std::string describe() const = 0;
  // Why the source is not delivering right now (device missing, stream down), or empty.
  // A daemon shows this while read() keeps returning false.
  virtual std::string last_error() const { return {}; }
};

// Opens the source named by `uri`. Throws headcast::Error on a malformed URI or on a
// problem retrying cannot fix (missing file, not a V4L2 capture device). A camera or
// stream that is merely absent right now is retried in the background instead.
// `limits` bounds every frame (see frame_decode.h): JPEG frames (V4L2 MJPEG, JPEG stills)
// are refused from their header, before decoding; frames FFmpeg decodes (video files,
// streams) are checked by size as they come and dropped as corrupt, and a video file
// whose declared size is over the limit is refused at open.
std::unique_ptr<FrameSource> open_frame_source(const std::string& uri,
                                               const DecodeLimits& limits = {});

}  // namespace headcast::capture
