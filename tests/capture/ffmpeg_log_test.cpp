// FFmpeg's messages through our log: the rate limiter lets a few lines per window through,
// counts the rest and reports the count when the next window opens.
#include <gtest/gtest.h>

#include "capture/ffmpeg_log.h"

namespace headcast::capture {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

TEST(FfmpegLog, AtMostAFewLinesPerWindowThenTheCountOfTheRest) {
  LogRateLimiter limiter(3, 60s);
  const Clock::time_point t0{};
  std::vector<std::string> out;
  for (int i = 0; i < 10; ++i)
    for (const std::string& line :
         limiter.offer("line " + std::to_string(i), t0 + std::chrono::seconds(2 * i)))
      out.push_back(line);
  EXPECT_EQ(out, (std::vector<std::string>{"line 0", "line 1", "line 2"}));
  // The next window: the count of the suppressed ones first, then the line.
  EXPECT_EQ(limiter.offer("late", t0 + 61s),
            (std::vector<std::string>{"(7 more lines suppressed)", "late"}));
  EXPECT_EQ(limiter.offer("again", t0 + 62s), (std::vector<std::string>{"again"}));
}

}  // namespace
}  // namespace headcast::capture
