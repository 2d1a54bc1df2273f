// The same V4L2 source code against an in-process fake device, through the injectable
// syscall table: checks the exact call discipline (every mmap unmapped, every open
// closed, STREAMOFF on teardown) and failure paths the emulator does not cover.
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "capture/v4l2_source.h"
#include "core/common/error.h"

namespace headcast::capture {
namespace {

using namespace std::chrono_literals;

constexpr int kFd = 4242;  // never a real fd here: every call on it goes to the fake
constexpr int kWidth = 320, kHeight = 240;
constexpr size_t kLength = kWidth * kHeight * 2;

struct FakeCamera {
  // Behaviour.
  uint32_t caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  int fail_dqbuf_after = -1;  // on the first open only: DQBUF fails with EIO after N frames
  bool never_ready = false;
  // Bookkeeping.
  int opens = 0, closes = 0, mmaps = 0, munmaps = 0, streamoffs = 0, dqbufs = 0;
  uint32_t sequence = 0;  // restarts at each open, like a driver's at STREAMON
  bool ready = false;     // a frame arrived (set by poll, taken by DQBUF)
  std::vector<std::vector<uint8_t>> memory;
  std::deque<uint32_t> queued;
};

FakeCamera* g_fake = nullptr;

int fake_open(const char*, int) {
  ++g_fake->opens;
  g_fake->sequence = 0;
  g_fake->ready = false;
  g_fake->queued.clear();
  return kFd;
}

int fake_close(int fd) {
  if (fd != kFd) return errno = EBADF, -1;
  ++g_fake->closes;
  return 0;
}

void fill_red(uint8_t* p) {
  for (size_t i = 0; i < kLength; i += 4) {  // BT.601 limited range red: Y 81, U 90, V 240
    p[i] = 81;
    p[i + 1] = 90;
    p[i + 2] = 81;
    p[i + 3] = 240;
  }
}

int fake_ioctl(int, unsigned long request, void* arg) {
  FakeCamera& c = *g_fake;
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* cap = static_cast<v4l2_capability*>(arg);
      std::memset(cap, 0, sizeof *cap);
      std::strcpy(reinterpret_cast<char*>(cap->card), "fake");
      cap->capabilities = c.caps;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto* d = static_cast<v4l2_fmtdesc*>(arg);
      if (d->index > 0) return errno = EINVAL, -1;
      d->pixelformat = V4L2_PIX_FMT_YUYV;
      return 0;
    }
    case VIDIOC_S_FMT: {  // this driver has exactly one size
      auto* f = static_cast<v4l2_format*>(arg);
      f->fmt.pix.width = kWidth;
      f->fmt.pix.height = kHeight;
      f->fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
      f->fmt.pix.bytesperline = kWidth * 2;
      f->fmt.pix.sizeimage = kLength;
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto* p = static_cast<v4l2_streamparm*>(arg);
      p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
      p->parm.capture.timeperframe = {1, 30};
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto* r = static_cast<v4l2_requestbuffers*>(arg);
      c.memory.assign(r->count, std::vector<uint8_t>(kLength));
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      b->length = kLength;
      b->m.offset = b->index * kLength;
      return 0;
    }
    case VIDIOC_QBUF: c.queued.push_back(static_cast<v4l2_buffer*>(arg)->index); return 0;
    case VIDIOC_DQBUF: {
      if (c.fail_dqbuf_after >= 0 && c.opens == 1 && c.dqbufs >= c.fail_dqbuf_after) return errno = EIO, -1;
      // One frame per poll(): after the first DQBUF of a wake-up there is nothing more.
      if (c.queued.empty() || !c.ready) return errno = EAGAIN, -1;
      c.ready = false;
      auto* b = static_cast<v4l2_buffer*>(arg);
      b->index = c.queued.front();
      c.queued.pop_front();
      fill_red(c.memory[b->index].data());
      b->bytesused = kLength;
      b->sequence = c.sequence++;
      b->flags = 0;  // no monotonic timestamp: the source must use its own clock
      ++c.dqbufs;
      return 0;
    }
    case VIDIOC_STREAMON: return 0;
    case VIDIOC_STREAMOFF: ++c.streamoffs; return 0;
    default: return errno = ENOTTY, -1;
  }
}

void* fake_mmap(void*, size_t length, int, int, int, off_t offset) {
  ++g_fake->mmaps;
  const size_t index = static_cast<size_t>(offset) / kLength;
  if (length != kLength || index >= g_fake->memory.size()) return MAP_FAILED;
  return g_fake->memory[index].data();
}

int fake_munmap(void*, size_t) {
  ++g_fake->munmaps;
  return 0;
}

int fake_poll(pollfd* fds, nfds_t, int timeout_ms) {
  if (g_fake->never_ready) {
    std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
    return 0;
  }
  std::this_thread::sleep_for(5ms);
  g_fake->ready = true;  // a frame has arrived
  fds[0].revents = POLLIN;
  return 1;
}

const V4l2Syscalls kFake{fake_open, fake_close, fake_ioctl, fake_mmap, fake_munmap, fake_poll};

class FakeV4l2 : public ::testing::Test {
 protected:
  void SetUp() override { g_fake = &camera_; }
  void TearDown() override { g_fake = nullptr; }
  static V4l2Options options() {
    V4l2Options o;
    o.request.path = "/dev/fake-video";
    o.request.format = PixelFormat::Mjpeg;  // the fake has only YUYV: the source falls back
    return o;
  }
  FakeCamera camera_;
};

TEST_F(FakeV4l2, DeliversFramesAndTearsDownCleanly) {
  {
    V4l2Source src(options(), kFake);
    EXPECT_THAT(src.describe(), ::testing::HasSubstr("(fake) YUYV 320x240 @30 fps, 4 buffers"));
    for (uint64_t i = 0; i < 3; ++i) {
      Frame f;
      ASSERT_TRUE(src.read(f, 1s));
      EXPECT_EQ(f.sequence, i);
      ASSERT_EQ(f.bgr.size(), cv::Size(kWidth, kHeight));
      const cv::Vec3b p = f.bgr.at<cv::Vec3b>(100, 100);
      EXPECT_LT(p[0], 30);
      EXPECT_LT(p[1], 30);
      EXPECT_GT(p[2], 220);
    }
    EXPECT_EQ(camera_.mmaps, 4);
  }
  EXPECT_EQ(camera_.opens, 1);
  EXPECT_EQ(camera_.closes, 1);
  EXPECT_EQ(camera_.munmaps, 4);
  EXPECT_EQ(camera_.streamoffs, 1);
}

TEST_F(FakeV4l2, DeviceErrorClosesAndReopens) {
  camera_.fail_dqbuf_after = 2;
  V4l2Source src(options(), kFake);
  Frame f;
  ASSERT_TRUE(src.read(f, 1s));
  ASSERT_TRUE(src.read(f, 1s));
  // The third DQBUF fails with EIO: the device is closed and reopened 100 ms later.
  ASSERT_TRUE(src.read(f, 2s)) << src.last_error();
  EXPECT_EQ(src.stats().reconnects, 1u);
  EXPECT_EQ(camera_.opens, 2);
  EXPECT_EQ(camera_.closes, 1);
  EXPECT_EQ(camera_.munmaps, 4);
  EXPECT_EQ(f.sequence, 2u);  // continues after the last delivered frame
}

TEST_F(FakeV4l2, DeviceWithoutStreamingIsAnError) {
  camera_.caps = V4L2_CAP_VIDEO_CAPTURE;  // e.g. a read()-only or metadata node
  try {
    V4l2Source src(options(), kFake);
    FAIL() << "accepted a device without V4L2_CAP_STREAMING";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("/dev/fake-video: is not a streaming video capture device"));
  }
  EXPECT_EQ(camera_.opens, camera_.closes);
}

TEST_F(FakeV4l2, StalledDeviceIsReopened) {
  camera_.never_ready = true;
  V4l2Options o = options();
  o.stall_timeout = 250ms;
  V4l2Source src(o, kFake);
  Frame f;
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(src.read(f, 200ms));
  EXPECT_EQ(src.stats().timeouts, 3u);
  EXPECT_GE(camera_.opens, 2);  // no frame for 250 ms: closed and opened again
  EXPECT_THAT(src.last_error(), ::testing::AnyOf(::testing::HasSubstr("no frame for 250 ms"), ::testing::Eq("")));
}

}  // namespace
}  // namespace headcast::capture
