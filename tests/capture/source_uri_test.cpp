#include "capture/source_uri.h"

#include <gtest/gtest.h>

#include "capture/frame_source.h"
#include "core/common/error.h"
#include "test_support.h"

namespace headcast::capture {
namespace {

TEST(SourceUri, SplitsSchemeTargetAndParameters) {
  const SourceUri u = parse_source_uri("v4l2:/dev/video0?width=1280&height=720&fps=30&format=mjpeg");
  EXPECT_EQ(u.scheme, "v4l2");
  EXPECT_EQ(u.target, "/dev/video0");
  EXPECT_EQ(u.params.at("width"), "1280");
  EXPECT_EQ(u.params.at("format"), "mjpeg");
}

TEST(SourceUri, ShorthandsAndSpellings) {
  EXPECT_EQ(parse_source_uri("v4l2:2").target, "/dev/video2");
  EXPECT_EQ(parse_source_uri("V4L2:///dev/video1").target, "/dev/video1");
  EXPECT_EQ(parse_source_uri("file:///tmp/a.mp4").target, "/tmp/a.mp4");
  const SourceUri plain = parse_source_uri("clips/a.mp4?loop=1");
  EXPECT_EQ(plain.scheme, "file");
  EXPECT_EQ(plain.target, "clips/a.mp4");
  EXPECT_EQ(plain.params.at("loop"), "1");
  EXPECT_EQ(parse_source_uri("./odd:name.mp4").scheme, "file");
  EXPECT_EQ(parse_source_uri("images:frames?fps=5").target, "frames");
}

TEST(SourceUri, NetworkUrlsPassThroughUntouched) {
  // The query belongs to the camera's server (IP Webcam, RTSP cameras), not to us.
  const SourceUri u = parse_source_uri("HTTP://192.168.1.20:8080/video?x=1&y");
  EXPECT_EQ(u.scheme, "http");
  EXPECT_EQ(u.target, "http://192.168.1.20:8080/video?x=1&y");
  EXPECT_TRUE(u.params.empty());
  EXPECT_EQ(parse_source_uri("rtsp://user:pw@cam/stream1").target, "rtsp://user:pw@cam/stream1");
}

// Each malformed URI must fail in open_frame_source with a sentence that names the problem.
void expect_error(const std::string& uri, const std::string& fragment) {
  try {
    open_frame_source(uri);
    ADD_FAILURE() << uri << " was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << uri << " -> " << e.what();
  }
}

TEST(SourceUri, MalformedUrisGiveClearErrors) {
  expect_error("", "empty");
  expect_error("v4l2:", "no path");
  expect_error("v4l2:?width=640", "no path");
  expect_error("v4l2:/dev/video0?width=abc", "width must be a whole number from 16 to 16384, not 'abc'");
  expect_error("v4l2:/dev/video0?width=0", "width must be");
  expect_error("v4l2:/dev/video0?fps=30&fps=25", "'fps' is given twice");
  expect_error("v4l2:/dev/video0?format=h264", "format must be mjpeg or yuyv, not 'h264'");
  expect_error("v4l2:/dev/video0?fsp=30", "unknown parameter 'fsp' for v4l2: (known: format, fps, height, width)");
  expect_error("v4l2:/dev/video0?width", "not of the form key=value");
  expect_error("v4l2:/dev/video0?width=640&", "empty parameter");
  expect_error("ftp://host/a.mp4", "unknown scheme 'ftp'");
  expect_error("http://", "needs a host");
  expect_error("rtsp:///stream", "needs a host");
  expect_error("file://otherhost/a.mp4", "only local paths");
  expect_error("file:a.mp4?realtime=maybe", "realtime must be 0 or 1, not 'maybe'");
  expect_error("images:dir?speed=2", "unknown parameter 'speed' for images:");
}

TEST(SourceUri, MissingMediaIsAClearError) {
  testing::TempDir dir;
  expect_error(dir.file("missing.mp4"), "does not exist");
  expect_error("file:" + dir.path(), "is a directory; use images:");
  expect_error("images:" + dir.file("nope"), "does not exist or is not a folder");
  expect_error("images:" + dir.path(), "holds no images");
  testing::write_file(dir.file("junk.mp4"), "this is not a video");
  expect_error(dir.file("junk.mp4"), "Cannot decode video file");
}

}  // namespace
}  // namespace headcast::capture
