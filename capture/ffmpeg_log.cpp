#include "capture/ffmpeg_log.h"

extern "C" {
#include <libavutil/log.h>
}

#include <algorithm>
#include <cstdarg>
#include <mutex>
#include <vector>

namespace headcast::capture {

std::vector<std::string> LogRateLimiter::offer(const std::string& line,
                                               std::chrono::steady_clock::time_point now) {
  std::vector<std::string> out;
  if (!started_ || now - window_start_ >= window_) {
    if (suppressed_ > 0)
      out.push_back("(" + std::to_string(suppressed_) + " more lines suppressed)");
    started_ = true;
    window_start_ = now;
    in_window_ = 0;
    suppressed_ = 0;
  }
  if (in_window_ < limit_) {
    ++in_window_;
    out.push_back(line);
  } else {
    ++suppressed_;
  }
  return out;
}

namespace {

struct FfmpegLog {
  std::mutex mutex;
  LogSink sink;
  LogRateLimiter limiter{kFfmpegLinesPerWindow, kFfmpegWindow};
  std::string partial;  // FFmpeg sometimes builds one line from several calls
  int print_prefix = 1;
};

FfmpegLog& state() {
  static FfmpegLog* s = new FfmpegLog;  // never destroyed: FFmpeg may log during exit
  return *s;
}

void callback(void* avcl, int level, const char* fmt, va_list args) {
  // The level OpenCV chose (AV_LOG_ERROR unless $OPENCV_FFMPEG_LOGLEVEL), at most warnings:
  // FFmpeg's info and debug chatter never reaches a log.
  if (level > std::min(av_log_get_level(), AV_LOG_WARNING)) return;
  FfmpegLog& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  char text[1024];
  av_log_format_line(avcl, level, fmt, args, text, sizeof text, &s.print_prefix);
  s.partial += text;
  if (s.partial.empty() || s.partial.back() != '\n') return;
  s.partial.pop_back();
  for (const std::string& line : s.limiter.offer(s.partial, std::chrono::steady_clock::now()))
    if (s.sink) s.sink(line);
  s.partial.clear();
}

}  // namespace

void route_ffmpeg_log(LogSink sink) {
  {
    std::lock_guard<std::mutex> lock(state().mutex);
    state().sink = std::move(sink);
  }
  av_log_set_callback(callback);
}

}  // namespace headcast::capture
