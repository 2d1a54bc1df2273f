// The one frame decoder (capture/frame_decode.h) against the inputs of issue 13: JPEGs
// that declare 40000x40000 and 30000x30000 pixels in 156 bytes, a truncated JPEG, a frame
// far larger than the camera's size. Each is refused before allocation with a reason,
// counted, and logged through the capture log (never raw stderr); the next good frame
// decodes.
#include <gtest/gtest.h>

#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "capture/capture_log.h"
#include "capture/frame_decode.h"
#include "tests/capture/jpeg_craft.h"

namespace headcast::capture {
namespace {

std::vector<uint8_t> encode(const cv::Mat& m) {
  std::vector<uint8_t> b;
  cv::imencode(".jpg", m, b, {cv::IMWRITE_JPEG_QUALITY, 90});
  return b;
}

cv::Mat gradient(int w, int h) {
  cv::Mat m(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b(x % 256, y % 256, (x + y) % 256);
  return m;
}

std::mutex g_lines_mutex;
std::vector<std::string> g_lines;
void remember(CaptureLogLevel, const std::string& line) {
  std::lock_guard<std::mutex> lock(g_lines_mutex);
  g_lines.push_back(line);
}

struct SinkGuard {
  SinkGuard() {
    g_lines.clear();
    set_capture_log_sink(&remember);
  }
  ~SinkGuard() { set_capture_log_sink(nullptr); }
};

bool decode(JpegDecoder& d, const std::string& bytes, cv::Mat& out, std::string* why) {
  return d.decode(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), out, why);
}

TEST(FrameDecode, TheCraftedJpegsAre156BytesWithAReadableHeader) {
  const std::string j = testing::jpeg_declaring(40000, 40000);
  EXPECT_EQ(j.size(), 156u);
  // This is the frame that made cv::imdecode throw its pixel-limit exception in
  // PushFrames (OpenCV's limit is 2^30 pixels; 40000x40000 is 1.6e9).
  const std::vector<uint8_t> bytes(j.begin(), j.end());
  EXPECT_THROW(cv::imdecode(bytes, cv::IMREAD_COLOR), cv::Exception);
  DecodeLimits roomy;
  roomy.max_pixels = uint64_t{1} << 40;
  roomy.max_side = 65535;
  std::string why;
  EXPECT_EQ(check_frame_size(40000, 40000, roomy, &why), Refusal::kNone);
}

TEST(FrameDecode, A156ByteJpegDeclaring40000x40000IsRefusedBeforeAllocationAndCounted) {
  SinkGuard sink;
  DecodeCounts counts;
  JpegDecoder d({}, &counts);
  for (int side : {40000, 30000}) {
    cv::Mat out;
    std::string why;
    ::testing::internal::CaptureStderr();
    EXPECT_FALSE(decode(d, testing::jpeg_declaring(side, side), out, &why));
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << "nothing raw on stderr";
    EXPECT_EQ(d.last_refusal(), Refusal::kTooLarge);
    EXPECT_NE(why.find(std::to_string(side) + "x" + std::to_string(side)), std::string::npos)
        << why;
    EXPECT_NE(why.find("over the limit"), std::string::npos) << why;
    EXPECT_TRUE(out.empty()) << "refused from the header: no output was allocated";
  }
  EXPECT_EQ(counts.of(Refusal::kTooLarge), 2u);
  EXPECT_EQ(counts.total(), 2u);
  ASSERT_FALSE(g_lines.empty());
  EXPECT_NE(g_lines[0].find("too_large"), std::string::npos) << g_lines[0];
  // The stream goes on: the next good frame decodes with the same decoder.
  cv::Mat out;
  const std::vector<uint8_t> good = encode(gradient(320, 240));
  ASSERT_TRUE(d.decode(good.data(), good.size(), out));
  EXPECT_EQ(out.cols, 320);
  EXPECT_EQ(out.rows, 240);
}

TEST(FrameDecode, TheDefaultLimitIs4096x4096AndConfigurable) {
  DecodeLimits l;
  EXPECT_EQ(check_frame_size(4096, 4096, l, nullptr), Refusal::kNone);
  EXPECT_EQ(check_frame_size(4097, 4096, l, nullptr), Refusal::kTooLarge);
  EXPECT_EQ(check_frame_size(40000, 1, l, nullptr), Refusal::kTooLarge)
      << "a thin frame over max_side";
  DecodeCounts counts;
  DecodeLimits small;
  small.max_pixels = 100 * 100;
  JpegDecoder d(small, &counts);
  const std::vector<uint8_t> good = encode(gradient(320, 240));
  cv::Mat out;
  EXPECT_FALSE(d.decode(good.data(), good.size(), out));
  EXPECT_EQ(d.last_refusal(), Refusal::kTooLarge);
  d.set_limits({});
  EXPECT_TRUE(d.decode(good.data(), good.size(), out));
}

TEST(FrameDecode, AFrameFarLargerThanTheCamerasSizeIsRefused) {
  DecodeCounts counts;
  DecodeLimits l;
  l.expected_width = 320;
  l.expected_height = 240;
  JpegDecoder d(l, &counts);
  const std::vector<uint8_t> big = encode(gradient(1280, 960));  // 4x the configured size
  cv::Mat out;
  std::string why;
  EXPECT_FALSE(d.decode(big.data(), big.size(), out, &why));
  EXPECT_EQ(d.last_refusal(), Refusal::kLargerThanCamera);
  EXPECT_NE(why.find("320x240"), std::string::npos) << why;
  EXPECT_EQ(counts.of(Refusal::kLargerThanCamera), 1u);
  const std::vector<uint8_t> same = encode(gradient(320, 240));
  EXPECT_TRUE(d.decode(same.data(), same.size(), out));
}

TEST(FrameDecode, ATruncatedJpegIsRefusedNotGreyFilledAndItsWarningGoesToTheLog) {
  SinkGuard sink;
  DecodeCounts counts;
  JpegDecoder d({}, &counts);
  const std::vector<uint8_t> full = encode(gradient(640, 480));
  const std::string truncated(full.begin(), full.begin() + full.size() / 2);
  cv::Mat out;
  std::string why;
  ::testing::internal::CaptureStderr();
  EXPECT_FALSE(decode(d, truncated, out, &why));
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "")
      << "libjpeg's warning must not go raw to stderr";
  EXPECT_EQ(d.last_refusal(), Refusal::kCorrupt);
  EXPECT_NE(why.find("truncated"), std::string::npos) << why;
  EXPECT_EQ(counts.of(Refusal::kCorrupt), 1u);
  ASSERT_EQ(g_lines.size(), 1u);
  EXPECT_NE(g_lines[0].find("corrupt"), std::string::npos) << g_lines[0];
  // libjpeg's own message is carried along ("premature end of data segment").
  EXPECT_NE(g_lines[0].find("JPEG"), std::string::npos) << g_lines[0];
  // The same decoder goes on with the next good frame.
  EXPECT_TRUE(d.decode(full.data(), full.size(), out));
  EXPECT_EQ(out.cols, 640);
}

TEST(FrameDecode, GarbageAndABrokenHeaderAreRefusedByReason) {
  DecodeCounts counts;
  JpegDecoder d({}, &counts);
  d.set_logging(false);
  cv::Mat out;
  EXPECT_FALSE(decode(d, "this is not a JPEG at all", out, nullptr));
  EXPECT_EQ(d.last_refusal(), Refusal::kNotJpeg);
  std::string header_only = testing::jpeg_declaring(64, 64).substr(0, 20);  // cut inside the DQT
  EXPECT_FALSE(decode(d, header_only, out, nullptr));
  EXPECT_EQ(d.last_refusal(), Refusal::kBadHeader);
  EXPECT_EQ(counts.of(Refusal::kNotJpeg), 1u);
  EXPECT_EQ(counts.of(Refusal::kBadHeader), 1u);
}

TEST(RateLimitedLog, LogsTheFirstEventThenAtMostOncePerIntervalWithTheSuppressedCount) {
  RateLimitedLog limit(std::chrono::hours(1));
  uint64_t suppressed = 99;
  EXPECT_TRUE(limit.should_log(suppressed));
  EXPECT_EQ(suppressed, 0u);
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(limit.should_log(suppressed));
  RateLimitedLog every(std::chrono::milliseconds(0));
  EXPECT_TRUE(every.should_log(suppressed));
  EXPECT_TRUE(every.should_log(suppressed));
}

}  // namespace
}  // namespace headcast::capture
