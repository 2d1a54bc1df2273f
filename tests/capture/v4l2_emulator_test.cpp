// The V4L2 source against the emulated camera (tools/v4l2_emulator, preloaded by ctest):
// the real libc path, the real V4L2 ioctl sequence.
#include <dlfcn.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "capture/frame_decode.h"
#include "capture/frame_source.h"
#include "core/common/error.h"
#include "test_support.h"

namespace headcast::capture {
namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;

constexpr const char* kDevice = "/dev/video-emu";

class EmulatedCamera : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!testing::emulator_loaded())
      GTEST_FAIL() << "needs the V4L2 emulator: run through ctest, or with "
                      "LD_PRELOAD=<build>/tools/v4l2_emulator/libheadcast_v4l2_emulator.so";
    control_ = dir_.file("control");
    testing::write_file(control_, "");
    setenv("HEADCAST_V4L2_EMU_CONTROL", control_.c_str(), 1);
    unsetenv("HEADCAST_V4L2_EMU_DEVICE");
    unsetenv("HEADCAST_V4L2_EMU_FORMATS");
    unsetenv("HEADCAST_V4L2_EMU_SOURCE");
  }
  void TearDown() override {
    unsetenv("HEADCAST_V4L2_EMU_FORMATS");
    unsetenv("HEADCAST_V4L2_EMU_SOURCE");
  }
  void control(const std::string& text) { testing::write_file(control_, text); }
  static std::unique_ptr<FrameSource> open(const std::string& query = "") {
    return open_frame_source(std::string("v4l2:") + kDevice + query);
  }

  testing::TempDir dir_;
  std::string control_;
};

// Colour bar 1 of the emulator's pattern is yellow (BGR 0,255,255).
void expect_pattern(const Frame& f) {
  const cv::Vec3b p = f.bgr.at<cv::Vec3b>(f.bgr.rows / 2, f.bgr.cols * 3 / 16);
  EXPECT_LT(p[0], 70);
  EXPECT_GT(p[1], 190);
  EXPECT_GT(p[2], 190);
  // The frame carries its own sequence number: we got exactly the buffer we claim.
  EXPECT_EQ(testing::read_code(f.bgr), f.sequence);
}

TEST_F(EmulatedCamera, NegotiatesMjpeg720p) {
  auto src = open("?width=1280&height=720&fps=30&format=mjpeg");
  EXPECT_THAT(src->describe(), HasSubstr("MJPEG 1280x720 @30 fps"));
  Frame f;
  ASSERT_TRUE(src->read(f, 2s)) << src->last_error();
  EXPECT_EQ(f.bgr.size(), cv::Size(1280, 720));
  EXPECT_EQ(f.bgr.type(), CV_8UC3);
  expect_pattern(f);
}

TEST_F(EmulatedCamera, AcceptsTheSizeTheDriverChooses) {
  auto big = open("?width=1920&height=1080&format=yuyv&fps=25");
  EXPECT_THAT(big->describe(), HasSubstr("YUYV 1280x720 @30 fps"));  // 25 fps is not offered
  big.reset();
  auto small = open("?width=320&height=200&format=yuyv");
  EXPECT_THAT(small->describe(), HasSubstr("YUYV 640x480"));
  Frame f;
  ASSERT_TRUE(small->read(f, 2s)) << small->last_error();
  EXPECT_EQ(f.bgr.size(), cv::Size(640, 480));
  expect_pattern(f);
}

TEST_F(EmulatedCamera, FallsBackToTheFormatTheDeviceHas) {
  setenv("HEADCAST_V4L2_EMU_FORMATS", "yuyv", 1);
  auto src = open("?format=mjpeg");
  EXPECT_THAT(src->describe(), HasSubstr("YUYV 640x480"));
  Frame f;
  ASSERT_TRUE(src->read(f, 2s)) << src->last_error();
  expect_pattern(f);
}

void expect_stream(FrameSource& src) {
  std::vector<Frame> frames;
  for (int i = 0; i < 15; ++i) {
    Frame f;
    ASSERT_TRUE(src.read(f, 2s)) << src.last_error();
    const int64_t age = testing::steady_now_us() - f.timestamp_us;
    EXPECT_GE(age, 0);
    // Timestamps are the device's CLOCK_MONOTONIC, not CLOCK_REALTIME (decades away) nor
    // the time since the stream started: the same clock as steady_clock, up to how long
    // the frame waited. 10 s is generous on a loaded machine and still tells them apart.
    EXPECT_LT(age, 10'000'000);
    expect_pattern(f);
    if (!frames.empty()) {
      EXPECT_GT(f.sequence, frames.back().sequence);
      EXPECT_GT(f.timestamp_us, frames.back().timestamp_us);
    }
    frames.push_back(f);
  }
  // The device clock advances ~33 ms per frame at 30 fps: never faster (the emulator's
  // timer never bursts to catch up), but slower on a loaded machine or under a sanitizer
  // (214 ms measured under ASan with 5 compiles beside it), so no upper bound.
  const double per_frame_ms = (frames.back().timestamp_us - frames.front().timestamp_us) / 1000.0 /
                              static_cast<double>(frames.back().sequence - frames.front().sequence);
  EXPECT_GT(per_frame_ms, 20);
  EXPECT_EQ(src.stats().delivered, 15u);
}

TEST_F(EmulatedCamera, StreamsMjpegFramesInOrder) {
  auto src = open("?format=mjpeg");
  expect_stream(*src);
}

TEST_F(EmulatedCamera, StreamsYuyvFramesInOrder) {
  auto src = open("?format=yuyv&width=1280&height=720");
  expect_stream(*src);
}

// The emulator's frame counter (its next sequence number): "n frames have passed" is an
// event to wait for, not a sleep that a loaded machine may stretch or shorten.
uint32_t frames_made() {
  using Fn = unsigned (*)();
  const auto fn = reinterpret_cast<Fn>(dlsym(RTLD_DEFAULT, "headcast_v4l2_emu_frames_made"));
  return fn != nullptr ? fn() : 0;
}

bool wait_for_frames_made(uint32_t n, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (frames_made() < n) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(5ms);  // polling a condition, with a generous deadline
  }
  return true;
}

TEST_F(EmulatedCamera, DeliversTheNewestFrameAfterASlowConsumer) {
  auto src = open("?fps=30");
  Frame first, next;
  ASSERT_TRUE(src->read(first, 2s)) << src->last_error();
  const uint64_t stale_before = src->stats().dropped_stale;
  // 10 frames pass while the consumer is away; only the 4 buffers can hold them, so the
  // driver drops the rest and the buffered ones (first + 1..4) are old.
  ASSERT_TRUE(wait_for_frames_made(static_cast<uint32_t>(first.sequence) + 11, 20s));
  const uint32_t made = frames_made();
  ASSERT_TRUE(src->read(next, 2s)) << src->last_error();
  // Fresh: not one of the buffered frames but the newest, made just before read() was
  // called or after it.
  EXPECT_GE(next.sequence + 1, made);
  EXPECT_GE(next.sequence - first.sequence, 10u);
  EXPECT_GE(src->stats().dropped_stale - stale_before, 4u);  // the 4 buffered frames
  expect_pattern(next);
}

TEST_F(EmulatedCamera, ReconnectsAfterUnplugAndReplug) {
  auto src = open();
  Frame f;
  ASSERT_TRUE(src->read(f, 2s)) << src->last_error();
  const uint64_t before = f.sequence;
  control("unplug");
  EXPECT_FALSE(src->read(f, 500ms));
  EXPECT_FALSE(src->read(f, 300ms));
  EXPECT_THAT(src->last_error(), HasSubstr("/dev/video-emu: cannot open: No such file or directory"));
  EXPECT_THAT(src->describe(), HasSubstr("not streaming"));
  control("plug");
  ASSERT_TRUE(src->read(f, 4s)) << src->last_error();
  EXPECT_EQ(src->stats().reconnects, 1u);
  EXPECT_GT(f.sequence, before);  // numbering continues across the reconnect
  EXPECT_EQ(src->last_error(), "");
  ASSERT_TRUE(src->read(f, 2s));
}

TEST_F(EmulatedCamera, ControlFunctionUnplugsToo) {
  using ControlFn = int (*)(const char*);
  const auto fn = reinterpret_cast<ControlFn>(dlsym(RTLD_DEFAULT, "headcast_v4l2_emu_control"));
  ASSERT_NE(fn, nullptr);
  EXPECT_EQ(fn("no such command"), -1);
  auto src = open();
  Frame f;
  ASSERT_TRUE(src->read(f, 2s));
  ASSERT_EQ(fn("unplug"), 0);
  EXPECT_FALSE(src->read(f, 400ms));
  ASSERT_EQ(fn("replug"), 0);
  ASSERT_TRUE(src->read(f, 4s)) << src->last_error();
  EXPECT_EQ(src->stats().reconnects, 1u);
}

TEST_F(EmulatedCamera, DropsAndCountsCorruptMjpegFrames) {
  control("corrupt 3");  // frames 2, 5, 8, ...: alternately truncated and with a broken header
  auto src = open("?format=mjpeg");
  for (int i = 0; i < 24; ++i) {
    Frame f;
    ASSERT_TRUE(src->read(f, 2s)) << src->last_error() << " corrupt=" << src->stats().corrupt
                                  << " delivered=" << src->stats().delivered << " " << src->describe();
    EXPECT_NE((f.sequence + 1) % 3, 0u) << "corrupt frame " << f.sequence << " was delivered";
    expect_pattern(f);
  }
  EXPECT_GE(src->stats().corrupt, 8u);
}

TEST_F(EmulatedCamera, DropsShortYuyvFrames) {
  control("corrupt 2");
  auto src = open("?format=yuyv");
  for (int i = 0; i < 8; ++i) {
    Frame f;
    ASSERT_TRUE(src->read(f, 2s)) << src->last_error();
    EXPECT_EQ(f.sequence % 2, 0u);
  }
  EXPECT_GE(src->stats().corrupt, 4u);
}

TEST_F(EmulatedCamera, SlowFramesReportTimeouts) {
  auto src = open();
  Frame f;
  ASSERT_TRUE(src->read(f, 2s));
  control("slow 300");
  int failed = 0;
  for (int i = 0; i < 5; ++i) failed += src->read(f, 100ms) ? 0 : 1;
  EXPECT_GE(failed, 2);
  EXPECT_GE(src->stats().timeouts, 2u);
  EXPECT_FALSE(src->finished());
  EXPECT_TRUE(src->read(f, 1s));  // slow frames still come
  control("normal");
  ASSERT_TRUE(src->read(f, 1s));
  EXPECT_TRUE(src->read(f, 200ms));
  EXPECT_EQ(src->stats().reconnects, 0u);  // slow is not dead
}

TEST_F(EmulatedCamera, MissingDeviceIsRetriedUntilItAppears) {
  control("unplug");
  auto src = open();  // no throw: the camera may be plugged in later
  Frame f;
  EXPECT_FALSE(src->read(f, 300ms));
  EXPECT_THAT(src->last_error(), HasSubstr("/dev/video-emu: cannot open: No such file or directory (retrying)"));
  control("");
  ASSERT_TRUE(src->read(f, 4s)) << src->last_error();
  expect_pattern(f);
}

TEST_F(EmulatedCamera, PlaysAVideoFileAsTheCamera) {
  const std::string clip = dir_.file("clip.avi");
  testing::write_test_video(clip, 10, 30);
  setenv("HEADCAST_V4L2_EMU_SOURCE", clip.c_str(), 1);
  auto src = open("?format=yuyv");
  Frame f;
  ASSERT_TRUE(src->read(f, 2s)) << src->last_error();
  EXPECT_EQ(f.bgr.size(), cv::Size(640, 480));
  const cv::Scalar mean = cv::mean(f.bgr(cv::Rect(0, 240, 640, 240)));  // the clip's fill colour
  EXPECT_NEAR(mean[0], 40, 15);
  EXPECT_NEAR(mean[1], 160, 15);
  EXPECT_NEAR(mean[2], 90, 15);
  EXPECT_LT(testing::read_code(f.bgr), 10u);  // one of the clip's frames
}

// libv4l2 and others call syscall() directly; the shim must answer there too.
TEST_F(EmulatedCamera, AnswersRawSyscalls) {
  const int fd = static_cast<int>(syscall(SYS_openat, AT_FDCWD, kDevice, O_RDWR | O_NONBLOCK));
  ASSERT_GE(fd, 0) << std::strerror(errno);
  v4l2_capability cap{};
  ASSERT_EQ(syscall(SYS_ioctl, fd, VIDIOC_QUERYCAP, &cap), 0);
  EXPECT_STREQ(reinterpret_cast<const char*>(cap.driver), "headcast_emu");
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = 640;
  fmt.fmt.pix.height = 480;
  fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_MJPEG;
  ASSERT_EQ(syscall(SYS_ioctl, fd, VIDIOC_S_FMT, &fmt), 0);
  v4l2_requestbuffers req{};
  req.count = 2;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  ASSERT_EQ(syscall(SYS_ioctl, fd, VIDIOC_REQBUFS, &req), 0);
  ASSERT_EQ(req.count, 2u);
  std::vector<std::pair<void*, size_t>> maps;
  for (uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    ASSERT_EQ(syscall(SYS_ioctl, fd, VIDIOC_QUERYBUF, &b), 0);
    void* p = reinterpret_cast<void*>(
        syscall(SYS_mmap, nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, b.m.offset));
    ASSERT_NE(p, MAP_FAILED);
    maps.emplace_back(p, b.length);
    ASSERT_EQ(syscall(SYS_ioctl, fd, VIDIOC_QBUF, &b), 0);
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  ASSERT_EQ(syscall(SYS_ioctl, fd, VIDIOC_STREAMON, &type), 0);
  pollfd p{fd, POLLIN, 0};
  ASSERT_EQ(poll(&p, 1, 2000), 1);
  EXPECT_TRUE(p.revents & POLLIN);
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  ASSERT_EQ(syscall(SYS_ioctl, fd, VIDIOC_DQBUF, &b), 0);
  const auto* bytes = static_cast<const uint8_t*>(maps[b.index].first);
  ASSERT_GT(b.bytesused, 100u);
  EXPECT_EQ(bytes[0], 0xFF);
  EXPECT_EQ(bytes[1], 0xD8);  // a JPEG
  cv::Mat bgr;
  JpegDecoder jpeg;
  EXPECT_TRUE(jpeg.decode(bytes, b.bytesused, bgr));
  EXPECT_EQ(syscall(SYS_ioctl, fd, VIDIOC_STREAMOFF, &type), 0);
  for (auto& m : maps) EXPECT_EQ(munmap(m.first, m.second), 0);
  EXPECT_EQ(syscall(SYS_close, fd), 0);
  EXPECT_EQ(syscall(SYS_getpid), getpid());  // everything else passes through
}

// The read() I/O method, and a plain blocking fd.
TEST_F(EmulatedCamera, ServesReadIo) {
  const int fd = ::open(kDevice, O_RDWR);
  ASSERT_GE(fd, 0);
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = 640;
  fmt.fmt.pix.height = 480;
  fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
  ASSERT_EQ(ioctl(fd, VIDIOC_S_FMT, &fmt), 0);
  std::vector<uint8_t> buf(fmt.fmt.pix.sizeimage);
  ASSERT_EQ(::read(fd, buf.data(), buf.size()), static_cast<ssize_t>(buf.size()));
  cv::Mat bgr;
  ASSERT_TRUE(decode_yuyv(buf.data(), buf.size(), 640, 480, 1280, bgr));
  const uint32_t first = testing::read_code(bgr);
  ASSERT_EQ(::read(fd, buf.data(), buf.size()), static_cast<ssize_t>(buf.size()));
  ASSERT_TRUE(decode_yuyv(buf.data(), buf.size(), 640, 480, 1280, bgr));
  EXPECT_GT(testing::read_code(bgr), first);
  EXPECT_EQ(::close(fd), 0);
}

// A third-party V4L2 client (OpenCV's own backend, which uses select()) works as well.
TEST_F(EmulatedCamera, WorksWithOpenCvsV4l2Backend) {
  cv::VideoCapture cap(kDevice, cv::CAP_V4L2);
  ASSERT_TRUE(cap.isOpened());
  cv::Mat m;
  ASSERT_TRUE(cap.read(m));
  EXPECT_EQ(m.cols, 640);
  EXPECT_EQ(m.rows, 480);
}

// These two need no emulator: the paths go to the real kernel.
TEST(V4l2Source, DeviceThatNeverExistsIsRetriedWithAClearError) {
  auto src = open_frame_source("v4l2:/dev/video-headcast-missing");
  Frame f;
  EXPECT_FALSE(src->read(f, 250ms));
  EXPECT_THAT(src->last_error(), HasSubstr("/dev/video-headcast-missing: cannot open: No such file or directory"));
  EXPECT_FALSE(src->finished());
}

TEST(V4l2Source, NonV4l2DeviceIsAnError) {
  try {
    open_frame_source("v4l2:/dev/null");
    FAIL() << "accepted /dev/null";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/dev/null: not a V4L2 device"));
  }
}

}  // namespace
}  // namespace headcast::capture
