// The V4L2 ioctls of the emulated device. Answers follow what the uvcvideo driver and
// vb2 do (ENOTTY for ioctls a camera lacks, EINVAL past the end of an enumeration,
// EBUSY for format changes while buffers exist), so programs take their usual paths.
#include <linux/videodev2.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "emu_device.h"
#include "real_libc.h"

namespace headcast::v4l2emu {
namespace {

int fail(int err) {
  errno = err;
  return -1;
}

std::vector<int> frame_rates(int configured) {
  std::vector<int> rates = {60, 30, 15, 5};
  if (std::find(rates.begin(), rates.end(), configured) == rates.end()) rates.push_back(configured);
  std::sort(rates.rbegin(), rates.rend());  // shortest interval first, as drivers list them
  return rates;
}

int nearest(const std::vector<int>& values, int wanted) {
  return *std::min_element(values.begin(), values.end(),
                           [&](int a, int b) { return std::abs(a - wanted) < std::abs(b - wanted); });
}

void copy_name(uint8_t* dst, size_t size, const char* src) {
  std::memset(dst, 0, size);
  std::strncpy(reinterpret_cast<char*>(dst), src, size - 1);
}

}  // namespace

int Device::ioctl(int fd, unsigned long request, void* arg) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (request == VIDIOC_DQBUF) refresh_control();
  if (handles_.count(fd) == 0) return fail(EBADF);
  if (dead(fd)) return fail(ENODEV);
  if (arg == nullptr) return fail(EFAULT);
  return do_ioctl(fd, request, arg, lock);
}

int Device::do_ioctl(int fd, unsigned long request, void* arg, std::unique_lock<std::mutex>& lock) {
  switch (request) {
    case VIDIOC_QUERYCAP: return querycap(static_cast<v4l2_capability*>(arg));
    case VIDIOC_ENUM_FMT: return enum_fmt(static_cast<v4l2_fmtdesc*>(arg));
    case VIDIOC_TRY_FMT: return try_fmt(static_cast<v4l2_format*>(arg));
    case VIDIOC_G_FMT: {
      auto* f = static_cast<v4l2_format*>(arg);
      if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
      f->fmt.pix = format_;
      return 0;
    }
    case VIDIOC_S_FMT: {
      if (streaming_ || !buffers_.empty() || reader_ >= 0) return fail(EBUSY);
      auto* f = static_cast<v4l2_format*>(arg);
      if (try_fmt(f) != 0) return -1;
      format_ = f->fmt.pix;
      return 0;
    }
    case VIDIOC_ENUM_FRAMESIZES: return enum_framesizes(static_cast<v4l2_frmsizeenum*>(arg));
    case VIDIOC_ENUM_FRAMEINTERVALS: return enum_frameintervals(static_cast<v4l2_frmivalenum*>(arg));
    case VIDIOC_G_PARM: return get_parm(static_cast<v4l2_streamparm*>(arg));
    case VIDIOC_S_PARM: return set_parm(static_cast<v4l2_streamparm*>(arg));
    case VIDIOC_REQBUFS: return reqbufs(fd, static_cast<v4l2_requestbuffers*>(arg));
    case VIDIOC_QUERYBUF: return querybuf(static_cast<v4l2_buffer*>(arg));
    case VIDIOC_QBUF: return qbuf(fd, static_cast<v4l2_buffer*>(arg));
    case VIDIOC_DQBUF: return dqbuf(fd, static_cast<v4l2_buffer*>(arg), lock);
    case VIDIOC_STREAMON:
    case VIDIOC_STREAMOFF: {
      if (*static_cast<int*>(arg) != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
      return request == VIDIOC_STREAMON ? streamon(fd, lock) : streamoff(fd, lock);
    }
    case VIDIOC_ENUMINPUT: {
      auto* in = static_cast<v4l2_input*>(arg);
      if (in->index != 0) return fail(EINVAL);
      const uint32_t index = in->index;
      std::memset(in, 0, sizeof *in);
      in->index = index;
      copy_name(in->name, sizeof in->name, "Camera 1");
      in->type = V4L2_INPUT_TYPE_CAMERA;
      return 0;
    }
    case VIDIOC_G_INPUT: *static_cast<int*>(arg) = 0; return 0;
    case VIDIOC_S_INPUT: return *static_cast<int*>(arg) == 0 ? 0 : fail(EINVAL);
    // A camera without controls: every control id is invalid.
    case VIDIOC_QUERYCTRL:
    case VIDIOC_QUERY_EXT_CTRL:
    case VIDIOC_QUERYMENU:
    case VIDIOC_G_CTRL:
    case VIDIOC_S_CTRL:
    case VIDIOC_G_EXT_CTRLS:
    case VIDIOC_S_EXT_CTRLS:
    case VIDIOC_TRY_EXT_CTRLS: return fail(EINVAL);
    // Cameras have no analogue TV standard.
    case VIDIOC_G_STD:
    case VIDIOC_S_STD:
    case VIDIOC_ENUMSTD:
    case VIDIOC_QUERYSTD: return fail(ENODATA);
    default: return fail(ENOTTY);
  }
}

int Device::querycap(v4l2_capability* cap) {
  std::memset(cap, 0, sizeof *cap);
  copy_name(cap->driver, sizeof cap->driver, "headcast_emu");
  copy_name(cap->card, sizeof cap->card, "headcast V4L2 emulator");
  copy_name(cap->bus_info, sizeof cap->bus_info, "platform:headcast-v4l2-emu");
  cap->version = (6u << 16) | (1u << 8);
  cap->device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING | V4L2_CAP_READWRITE;
  cap->capabilities = cap->device_caps | V4L2_CAP_DEVICE_CAPS;
  return 0;
}

int Device::enum_fmt(v4l2_fmtdesc* desc) {
  if (desc->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || desc->index >= config_.formats.size()) return fail(EINVAL);
  const uint32_t index = desc->index, fourcc = config_.formats[index];
  std::memset(desc, 0, sizeof *desc);
  desc->index = index;
  desc->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  desc->pixelformat = fourcc;
  desc->flags = fourcc == V4L2_PIX_FMT_MJPEG ? V4L2_FMT_FLAG_COMPRESSED : 0;
  copy_name(desc->description, sizeof desc->description,
            fourcc == V4L2_PIX_FMT_MJPEG ? "Motion-JPEG" : "YUYV 4:2:2");
  return 0;
}

int Device::try_fmt(v4l2_format* f) {
  if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
  v4l2_pix_format& p = f->fmt.pix;
  // An unknown format or size is replaced, not refused: the V4L2 rule for S_FMT/TRY_FMT.
  if (std::find(config_.formats.begin(), config_.formats.end(), p.pixelformat) == config_.formats.end())
    p.pixelformat = config_.formats[0];
  const auto best = std::min_element(config_.sizes.begin(), config_.sizes.end(), [&](auto a, auto b) {
    auto cost = [&](std::pair<int, int> s) {
      return std::abs(s.first - static_cast<int>(p.width)) + std::abs(s.second - static_cast<int>(p.height));
    };
    return cost(a) < cost(b);
  });
  const uint32_t fourcc = p.pixelformat;
  std::memset(&p, 0, sizeof p);
  p.pixelformat = fourcc;
  p.width = static_cast<uint32_t>(best->first);
  p.height = static_cast<uint32_t>(best->second);
  p.field = V4L2_FIELD_NONE;
  p.bytesperline = fourcc == V4L2_PIX_FMT_YUYV ? p.width * 2 : 0;
  p.sizeimage = p.width * p.height * 2;
  p.colorspace = fourcc == V4L2_PIX_FMT_MJPEG ? V4L2_COLORSPACE_JPEG : V4L2_COLORSPACE_SRGB;
  return 0;
}

int Device::enum_framesizes(v4l2_frmsizeenum* e) {
  if (std::find(config_.formats.begin(), config_.formats.end(), e->pixel_format) == config_.formats.end() ||
      e->index >= config_.sizes.size())
    return fail(EINVAL);
  e->type = V4L2_FRMSIZE_TYPE_DISCRETE;
  e->discrete.width = static_cast<uint32_t>(config_.sizes[e->index].first);
  e->discrete.height = static_cast<uint32_t>(config_.sizes[e->index].second);
  return 0;
}

int Device::enum_frameintervals(v4l2_frmivalenum* e) {
  const bool format_ok =
      std::find(config_.formats.begin(), config_.formats.end(), e->pixel_format) != config_.formats.end();
  const bool size_ok = std::find(config_.sizes.begin(), config_.sizes.end(),
                                 std::make_pair(static_cast<int>(e->width), static_cast<int>(e->height))) !=
                       config_.sizes.end();
  const std::vector<int> rates = frame_rates(config_.fps);
  if (!format_ok || !size_ok || e->index >= rates.size()) return fail(EINVAL);
  e->type = V4L2_FRMIVAL_TYPE_DISCRETE;
  e->discrete.numerator = 1;
  e->discrete.denominator = static_cast<uint32_t>(rates[e->index]);
  return 0;
}

int Device::get_parm(v4l2_streamparm* p) {
  if (p->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
  std::memset(&p->parm.capture, 0, sizeof p->parm.capture);
  p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
  p->parm.capture.timeperframe.numerator = 1;
  p->parm.capture.timeperframe.denominator = static_cast<uint32_t>(fps_);
  p->parm.capture.readbuffers = 2;
  return 0;
}

int Device::set_parm(v4l2_streamparm* p) {
  if (p->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
  if (streaming_) return fail(EBUSY);
  const v4l2_fract t = p->parm.capture.timeperframe;
  if (t.numerator != 0 && t.denominator != 0) {
    const int wanted = static_cast<int>((t.denominator + t.numerator / 2) / t.numerator);
    fps_ = nearest(frame_rates(config_.fps), std::max(wanted, 1));
  }
  return get_parm(p);
}

int Device::reqbufs(int fd, v4l2_requestbuffers* req) {
  if (req->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || req->memory != V4L2_MEMORY_MMAP) return fail(EINVAL);
  if (reader_ >= 0) return fail(EBUSY);
  if (owner_ >= 0 && owner_ != fd) {
    if (!dead(owner_)) return fail(EBUSY);
    free_buffers();  // left behind by a handle of an unplugged device
  }
  if (streaming_) return fail(EBUSY);
  free_buffers();
  std::memset(req->reserved, 0, sizeof req->reserved);
  req->capabilities = V4L2_BUF_CAP_SUPPORTS_MMAP;
  if (req->count == 0) return 0;
  const uint32_t count = std::clamp<uint32_t>(req->count, 2, 16);
  const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
  const size_t length = (format_.sizeimage + page - 1) / page * page;
  memfd_ = memfd_create("headcast-v4l2-emu", MFD_CLOEXEC);
  if (memfd_ < 0) return -1;
  memory_size_ = length * count;
  if (ftruncate(memfd_, static_cast<off_t>(memory_size_)) != 0) {
    free_buffers();
    return fail(ENOMEM);
  }
  void* mem = real().mmap(nullptr, memory_size_, PROT_READ | PROT_WRITE, MAP_SHARED, memfd_, 0);
  if (mem == MAP_FAILED) {
    memory_ = nullptr;
    free_buffers();
    return fail(ENOMEM);
  }
  memory_ = static_cast<uint8_t*>(mem);
  buffers_.resize(count);
  for (uint32_t i = 0; i < count; ++i) {
    buffers_[i].offset = i * length;
    buffers_[i].length = length;
  }
  owner_ = fd;
  req->count = count;
  return 0;
}

void Device::fill_buffer_info(uint32_t index, v4l2_buffer* b) const {
  const Buffer& buf = buffers_[index];
  std::memset(b, 0, sizeof *b);
  b->index = index;
  b->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b->memory = V4L2_MEMORY_MMAP;
  b->m.offset = static_cast<uint32_t>(buf.offset);
  b->length = static_cast<uint32_t>(buf.length);
  b->bytesused = buf.bytesused;
  b->sequence = buf.sequence;
  b->timestamp = buf.timestamp;
  b->field = V4L2_FIELD_NONE;
  b->flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
  if (buf.state == Buffer::Queued) b->flags |= V4L2_BUF_FLAG_QUEUED;
  if (buf.state == Buffer::Done) b->flags |= V4L2_BUF_FLAG_DONE;
}

int Device::querybuf(v4l2_buffer* b) {
  if (b->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b->memory != V4L2_MEMORY_MMAP || b->index >= buffers_.size())
    return fail(EINVAL);
  fill_buffer_info(b->index, b);
  return 0;
}

int Device::qbuf(int fd, v4l2_buffer* b) {
  if (fd != owner_) return fail(EBUSY);
  if (b->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b->memory != V4L2_MEMORY_MMAP || b->index >= buffers_.size() ||
      buffers_[b->index].state != Buffer::User)
    return fail(EINVAL);
  buffers_[b->index].state = Buffer::Queued;
  queued_.push_back(b->index);
  fill_buffer_info(b->index, b);
  return 0;
}

int Device::dqbuf(int fd, v4l2_buffer* b, std::unique_lock<std::mutex>& lock) {
  if (fd != owner_) return fail(EBUSY);
  if (b->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b->memory != V4L2_MEMORY_MMAP) return fail(EINVAL);
  while (done_.empty()) {
    if (dead(fd)) return fail(ENODEV);
    if (!streaming_) return fail(EINVAL);
    if (nonblocking(fd)) return fail(EAGAIN);
    changed_.wait(lock);
  }
  const uint32_t index = done_.front();
  done_.pop_front();
  buffers_[index].state = Buffer::User;
  fill_buffer_info(index, b);
  if (done_.empty()) unsignal(fd);
  return 0;
}

int Device::streamon(int fd, std::unique_lock<std::mutex>& lock) {
  if (owner_ < 0) return fail(EINVAL);  // no buffers requested
  if (fd != owner_) return fail(EBUSY);
  if (streaming_) return 0;
  streaming_ = true;
  start_timer(lock);
  return 0;
}

int Device::streamoff(int fd, std::unique_lock<std::mutex>& lock) {
  if (owner_ < 0) return 0;
  if (fd != owner_) return fail(EBUSY);
  streaming_ = false;
  stop_timer(lock);
  queued_.clear();
  done_.clear();
  for (Buffer& b : buffers_) b.state = Buffer::User;
  unsignal(fd);
  changed_.notify_all();
  return 0;
}

}  // namespace headcast::v4l2emu
