#include "capture/v4l2_device.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace headcast::capture {
namespace {

uint32_t fourcc_of(PixelFormat f) { return f == PixelFormat::Mjpeg ? V4L2_PIX_FMT_MJPEG : V4L2_PIX_FMT_YUYV; }

std::string fourcc_text(uint32_t f) {
  std::string s;
  for (int i = 0; i < 4; ++i) s += static_cast<char>((f >> (8 * i)) & 0xFF);
  return s;
}

}  // namespace

bool V4l2Device::fail(V4l2Failure& failure, const std::string& step, bool permanent) const {
  failure.err = errno;
  failure.permanent = permanent;
  failure.message = path_ + ": " + step + (failure.err ? std::string(": ") + std::strerror(failure.err) : "");
  if (failure.err == EBUSY) failure.message += " (another program may be using the camera)";
  return false;
}

std::unique_ptr<V4l2Device> V4l2Device::open(const V4l2Request& request, const V4l2Syscalls& sys,
                                             V4l2Failure& failure) {
  std::unique_ptr<V4l2Device> dev(new V4l2Device(sys, request.path));
  if (!dev->setup(request, failure)) return nullptr;  // the destructor undoes what was done
  return dev;
}

bool V4l2Device::setup(const V4l2Request& request, V4l2Failure& failure) {
  // Non-blocking so that DQBUF never blocks: poll() does the waiting, with a timeout.
  fd_ = sys_.open(path_.c_str(), O_RDWR | O_NONBLOCK);
  if (fd_ < 0) {
    // EACCES is a set-up problem (the user is not in the 'video' group), not a glitch.
    const bool denied = errno == EACCES || errno == EPERM;
    return fail(failure, denied ? "cannot open (is the user in the 'video' group?)" : "cannot open", denied);
  }
  v4l2_capability cap{};
  if (xioctl(sys_, fd_, VIDIOC_QUERYCAP, &cap) != 0)
    return fail(failure, "not a V4L2 device (VIDIOC_QUERYCAP failed)", errno == ENOTTY || errno == EINVAL);
  const uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
    errno = 0;
    return fail(failure, "is not a streaming video capture device (it may be a metadata or output node; try another /dev/videoN)", true);
  }
  format_.card.assign(reinterpret_cast<const char*>(cap.card), strnlen(reinterpret_cast<const char*>(cap.card), sizeof cap.card));
  if (!negotiate(request, failure)) return false;

  v4l2_requestbuffers req{};
  req.count = static_cast<uint32_t>(request.buffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(sys_, fd_, VIDIOC_REQBUFS, &req) != 0) return fail(failure, "VIDIOC_REQBUFS failed");
  if (req.count < 2) {
    errno = ENOMEM;
    return fail(failure, "the driver granted fewer than 2 buffers");
  }
  if (!map_buffers(static_cast<int>(req.count), failure)) return false;
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(sys_, fd_, VIDIOC_STREAMON, &type) != 0) return fail(failure, "VIDIOC_STREAMON failed");
  streaming_ = true;
  return true;
}

bool V4l2Device::negotiate(const V4l2Request& request, V4l2Failure& failure) {
  // Prefer the requested format; fall back to the other one we can decode.
  bool has_mjpeg = false, has_yuyv = false;
  std::string offered;
  v4l2_fmtdesc desc{};
  desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  for (desc.index = 0; xioctl(sys_, fd_, VIDIOC_ENUM_FMT, &desc) == 0; ++desc.index) {
    has_mjpeg |= desc.pixelformat == V4L2_PIX_FMT_MJPEG || desc.pixelformat == V4L2_PIX_FMT_JPEG;
    has_yuyv |= desc.pixelformat == V4L2_PIX_FMT_YUYV;
    offered += (offered.empty() ? "" : ", ") + fourcc_text(desc.pixelformat);
  }
  if (errno != EINVAL) return fail(failure, "VIDIOC_ENUM_FMT failed");
  PixelFormat chosen = request.format;
  if (chosen == PixelFormat::Mjpeg && !has_mjpeg) chosen = PixelFormat::Yuyv;
  if (chosen == PixelFormat::Yuyv && !has_yuyv) chosen = PixelFormat::Mjpeg;
  if ((chosen == PixelFormat::Mjpeg && !has_mjpeg) || (chosen == PixelFormat::Yuyv && !has_yuyv)) {
    errno = 0;
    return fail(failure, "offers only " + (offered.empty() ? std::string("no formats") : offered) +
                             "; headcast reads MJPEG or YUYV", true);
  }

  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<uint32_t>(request.width);
  fmt.fmt.pix.height = static_cast<uint32_t>(request.height);
  fmt.fmt.pix.pixelformat = fourcc_of(chosen);
  fmt.fmt.pix.field = V4L2_FIELD_ANY;
  if (xioctl(sys_, fd_, VIDIOC_S_FMT, &fmt) != 0) return fail(failure, "VIDIOC_S_FMT failed");
  // The driver may adjust everything; we accept its size but need a format we decode.
  const uint32_t got = fmt.fmt.pix.pixelformat;
  if (got == V4L2_PIX_FMT_MJPEG || got == V4L2_PIX_FMT_JPEG) {
    format_.format = PixelFormat::Mjpeg;
  } else if (got == V4L2_PIX_FMT_YUYV) {
    format_.format = PixelFormat::Yuyv;
  } else {
    errno = 0;
    return fail(failure, "the driver switched to format " + fourcc_text(got) + ", which headcast cannot read", true);
  }
  format_.width = static_cast<int>(fmt.fmt.pix.width);
  format_.height = static_cast<int>(fmt.fmt.pix.height);
  format_.stride = format_.format == PixelFormat::Yuyv
                       ? std::max(static_cast<int>(fmt.fmt.pix.bytesperline), format_.width * 2)
                       : 0;
  if (format_.width <= 0 || format_.height <= 0) {
    errno = EINVAL;
    return fail(failure, "the driver returned an empty frame size");
  }

  // Frame rate: optional in V4L2; a driver without TIMEPERFRAME streams at its own pace.
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(sys_, fd_, VIDIOC_G_PARM, &parm) == 0 && (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
    parm.parm.capture.timeperframe.numerator = 1;
    parm.parm.capture.timeperframe.denominator = static_cast<uint32_t>(request.fps);
    xioctl(sys_, fd_, VIDIOC_S_PARM, &parm);  // failure keeps the driver's rate; G_PARM tells
    if (xioctl(sys_, fd_, VIDIOC_G_PARM, &parm) == 0 && parm.parm.capture.timeperframe.numerator)
      format_.fps = static_cast<double>(parm.parm.capture.timeperframe.denominator) /
                    parm.parm.capture.timeperframe.numerator;
  }
  return true;
}

bool V4l2Device::map_buffers(int count, V4l2Failure& failure) {
  buffers_.reserve(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = static_cast<uint32_t>(i);
    if (xioctl(sys_, fd_, VIDIOC_QUERYBUF, &buf) != 0) return fail(failure, "VIDIOC_QUERYBUF failed");
    void* addr = sys_.mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buf.m.offset);
    if (addr == MAP_FAILED) return fail(failure, "mmap of a capture buffer failed");
    buffers_.push_back({addr, buf.length});
  }
  for (int i = 0; i < count; ++i)
    if (!requeue(i, failure)) return false;
  return true;
}

V4l2Device::~V4l2Device() {
  if (fd_ < 0) return;
  if (streaming_) {
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(sys_, fd_, VIDIOC_STREAMOFF, &type);  // fails harmlessly on an unplugged device
  }
  for (const Mapping& m : buffers_) sys_.munmap(m.addr, m.length);
  if (!buffers_.empty()) {
    // Releasing the buffers explicitly lets the next open of this device allocate anew
    // even if some other reference to this fd lingers.
    v4l2_requestbuffers req{};
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    xioctl(sys_, fd_, VIDIOC_REQBUFS, &req);
  }
  sys_.close(fd_);
}

V4l2Device::Wait V4l2Device::wait(int timeout_ms, V4l2Failure& failure) {
  pollfd p{fd_, POLLIN, 0};
  const int r = sys_.poll(&p, 1, timeout_ms < 0 ? 0 : timeout_ms);
  if (r < 0) {
    if (errno == EINTR) return Wait::Timeout;  // the caller loops until its deadline
    fail(failure, "poll failed");
    return Wait::Lost;
  }
  if (r == 0) return Wait::Timeout;
  // We always keep buffers queued, so POLLERR here is the driver saying the device is
  // gone (unplugged USB camera), not "nothing queued".
  if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) {
    errno = ENODEV;
    fail(failure, "the device reported an error (unplugged?)");
    return Wait::Lost;
  }
  return Wait::Ready;
}

bool V4l2Device::dequeue_one(Filled& out, bool& empty, V4l2Failure& failure) {
  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  empty = false;
  if (xioctl(sys_, fd_, VIDIOC_DQBUF, &buf) != 0) {
    if (errno == EAGAIN) {
      empty = true;
      return true;
    }
    return fail(failure, "VIDIOC_DQBUF failed");
  }
  if (buf.index >= buffers_.size()) {
    errno = EINVAL;
    return fail(failure, "the driver returned an unknown buffer index");
  }
  --queued_;
  out.index = static_cast<int>(buf.index);
  out.data = static_cast<const uint8_t*>(buffers_[buf.index].addr);
  out.bytes = std::min<size_t>(buf.bytesused, buffers_[buf.index].length);
  out.sequence = buf.sequence;
  out.error_flag = (buf.flags & V4L2_BUF_FLAG_ERROR) != 0;
  out.timestamp_us = (buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC
                         ? static_cast<int64_t>(buf.timestamp.tv_sec) * 1000000 + buf.timestamp.tv_usec
                         : -1;
  return true;
}

bool V4l2Device::dequeue_newest(Filled& newest, Drained& drained, V4l2Failure& failure) {
  const int queued_before = queued_;
  drained = Drained{};
  newest = Filled{};
  for (;;) {
    Filled f;
    bool empty = false;
    if (!dequeue_one(f, empty, failure)) return false;
    if (empty) break;
    if (newest.index >= 0 && !requeue(newest.index, failure)) return false;
    newest = f;
    ++drained.count;
  }
  drained.emptied_queue = drained.count > 0 && drained.count >= queued_before;
  return true;
}

bool V4l2Device::requeue(int index, V4l2Failure& failure) {
  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  buf.index = static_cast<uint32_t>(index);
  if (xioctl(sys_, fd_, VIDIOC_QBUF, &buf) != 0) return fail(failure, "VIDIOC_QBUF failed");
  ++queued_;
  return true;
}

}  // namespace headcast::capture
