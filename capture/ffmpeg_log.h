#pragma once
// FFmpeg (used through OpenCV's videoio for files, http:// and rtsp://) prints its own
// messages on stderr: an unreachable camera gives a line per reconnect attempt (every 2 s),
// forever. route_ffmpeg_log() sends them to the caller's log instead, at the level OpenCV
// set for FFmpeg (errors; warnings at most), and at most kFfmpegLinesPerWindow per
// kFfmpegWindow (the rest are counted, and the count is reported when the window has passed).
//
// Why av_log_set_callback and not OpenCV's log level: OpenCV's level only governs its own
// messages; FFmpeg's go through libavutil's logger, which OpenCV leaves at FFmpeg's default
// callback (it replaces it only when OPENCV_FFMPEG_DEBUG is set).
#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace headcast::capture {

constexpr int kFfmpegLinesPerWindow = 3;
constexpr std::chrono::seconds kFfmpegWindow{60};

using LogSink = std::function<void(const std::string& line)>;

// Installs the sink (one for the process; the latest call wins). Lines come without their
// trailing newline, prefixed with FFmpeg's component ("[tcp @ 0x...] Connection refused").
void route_ffmpeg_log(LogSink sink);

// The rate limiter on its own, for tests: lets `lines_per_window` lines through per
// `window`; offer() returns the lines to emit now (possibly a "N more suppressed" note
// before the line).
class LogRateLimiter {
 public:
  LogRateLimiter(int lines_per_window, std::chrono::steady_clock::duration window)
      : limit_(lines_per_window), window_(window) {}
  std::vector<std::string> offer(const std::string& line,
                                 std::chrono::steady_clock::time_point now);

 private:
  int limit_;
  std::chrono::steady_clock::duration window_;
  std::chrono::steady_clock::time_point window_start_{};
  bool started_ = false;
  int in_window_ = 0;
  long suppressed_ = 0;
};

}  // namespace headcast::capture
