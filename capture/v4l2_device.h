#pragma once
// One open, streaming V4L2 capture device: format negotiation, mmap'ed buffers and the
// queue/dequeue cycle. It knows nothing about reconnecting or decoding (v4l2_source does
// that); it reports failures with errno so the caller can tell "unplugged" from "wrong
// device". Teardown (STREAMOFF, munmap, close) happens in the destructor.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "capture/v4l2_syscalls.h"

namespace headcast::capture {

enum class PixelFormat { Mjpeg, Yuyv };

struct V4l2Request {
  std::string path = "/dev/video0";
  int width = 640;
  int height = 480;
  int fps = 30;
  PixelFormat format = PixelFormat::Mjpeg;
  int buffers = 4;
};

// What the driver actually agreed to; it may differ from the request.
struct V4l2Format {
  PixelFormat format = PixelFormat::Mjpeg;
  int width = 0;
  int height = 0;
  int stride = 0;       // bytes per row (YUYV); 0 for MJPEG
  double fps = 0;       // 0 when the driver does not say
  std::string card;     // the device's name, for describe()
};

struct V4l2Failure {
  int err = 0;             // errno of the call that failed
  std::string message;     // a full sentence naming the device and the step
  bool permanent = false;  // retrying cannot help (not a capture device, no usable format)
};

class V4l2Device {
 public:
  struct Filled {
    int index = -1;
    const uint8_t* data = nullptr;
    size_t bytes = 0;
    uint32_t sequence = 0;
    int64_t timestamp_us = -1;  // CLOCK_MONOTONIC, or -1 when the driver uses another clock
    bool error_flag = false;    // the driver marked the buffer as damaged
  };
  struct Drained {
    int count = 0;             // buffers dequeued; all but the newest went straight back
    bool emptied_queue = false;  // every queued buffer was full: the driver may have dropped newer frames
  };
  enum class Wait { Ready, Timeout, Lost };

  // Opens and starts streaming, or returns nullptr with `failure` filled in.
  static std::unique_ptr<V4l2Device> open(const V4l2Request& request, const V4l2Syscalls& sys,
                                          V4l2Failure& failure);
  ~V4l2Device();
  V4l2Device(const V4l2Device&) = delete;
  V4l2Device& operator=(const V4l2Device&) = delete;

  const V4l2Format& format() const { return format_; }
  int buffer_count() const { return static_cast<int>(buffers_.size()); }

  // Waits until a filled buffer is ready. Lost: the device reported an error (unplugged).
  Wait wait(int timeout_ms, V4l2Failure& failure);
  // Dequeues every filled buffer, keeps the newest in `newest` and re-queues the others.
  // Returns false when the device failed.
  bool dequeue_newest(Filled& newest, Drained& drained, V4l2Failure& failure);
  // Gives a buffer back to the driver once its contents have been used.
  bool requeue(int index, V4l2Failure& failure);

 private:
  struct Mapping {
    void* addr = nullptr;
    size_t length = 0;
  };
  V4l2Device(const V4l2Syscalls& sys, std::string path) : sys_(sys), path_(std::move(path)) {}
  bool setup(const V4l2Request& request, V4l2Failure& failure);
  bool negotiate(const V4l2Request& request, V4l2Failure& failure);
  bool map_buffers(int count, V4l2Failure& failure);
  bool fail(V4l2Failure& failure, const std::string& step, bool permanent = false) const;
  bool dequeue_one(Filled& out, bool& empty, V4l2Failure& failure);

  const V4l2Syscalls& sys_;
  std::string path_;
  int fd_ = -1;
  bool streaming_ = false;
  int queued_ = 0;
  V4l2Format format_;
  std::vector<Mapping> buffers_;
};

}  // namespace headcast::capture
