#include "emu_device.h"

#include <fcntl.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "real_libc.h"

namespace headcast::v4l2emu {
namespace {

constexpr int kMaxFds = 65536;
std::atomic<bool> g_emulated[kMaxFds];
std::atomic<int> g_emulated_count{0};

void set_emulated(int fd, bool on) {
  if (fd < 0 || fd >= kMaxFds) return;
  if (g_emulated[fd].exchange(on) != on) g_emulated_count += on ? 1 : -1;
}

std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

}  // namespace

bool is_emulated_fd(int fd) {
  return fd >= 0 && fd < kMaxFds && g_emulated_count.load(std::memory_order_relaxed) > 0 &&
         g_emulated[fd].load(std::memory_order_relaxed);
}

bool any_emulated_fd() { return g_emulated_count.load(std::memory_order_relaxed) > 0; }

std::string emulated_device_path() { return env_or("HEADCAST_V4L2_EMU_DEVICE", "/dev/video-emu"); }

EmuConfig EmuConfig::from_environment() {
  EmuConfig c;
  c.source = env_or("HEADCAST_V4L2_EMU_SOURCE", "pattern");
  c.fps = std::clamp(std::atoi(env_or("HEADCAST_V4L2_EMU_FPS", "30").c_str()), 1, 120);
  c.control_path = env_or("HEADCAST_V4L2_EMU_CONTROL", "");
  std::stringstream formats(env_or("HEADCAST_V4L2_EMU_FORMATS", "mjpeg,yuyv"));
  for (std::string f; std::getline(formats, f, ',');) {
    if (f == "mjpeg" || f == "MJPG") c.formats.push_back(V4L2_PIX_FMT_MJPEG);
    if (f == "yuyv" || f == "YUYV") c.formats.push_back(V4L2_PIX_FMT_YUYV);
  }
  if (c.formats.empty()) c.formats = {V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_YUYV};
  std::stringstream sizes(env_or("HEADCAST_V4L2_EMU_SIZES", "640x480,1280x720"));
  for (std::string s; std::getline(sizes, s, ',');) {
    int w = 0, h = 0;
    if (std::sscanf(s.c_str(), "%dx%d", &w, &h) == 2 && w >= 16 && h >= 16 && w % 2 == 0)
      c.sizes.emplace_back(w, h);
  }
  if (c.sizes.empty()) c.sizes = {{640, 480}, {1280, 720}};
  return c;
}

Device& Device::instance() {
  static Device* device = new Device;  // leaked on purpose, see the header
  return *device;
}

bool Device::dead(int fd) const {
  const auto it = handles_.find(fd);
  return it == handles_.end() || it->second.generation != generation_ || !control_.plugged;
}

void Device::signal(int fd) {
  auto it = handles_.find(fd);
  if (it == handles_.end() || it->second.signaled) return;
  const uint64_t one = 1;
  if (::write(fd, &one, sizeof one) == sizeof one) it->second.signaled = true;
}

void Device::unsignal(int fd) {
  auto it = handles_.find(fd);
  if (it == handles_.end() || !it->second.signaled) return;
  uint64_t value;
  // The counter is non-zero, so this read never blocks, even on a blocking eventfd.
  if (real().read(fd, &value, sizeof value) == sizeof value) it->second.signaled = false;
}

bool Device::nonblocking(int fd) const { return (::fcntl(fd, F_GETFL) & O_NONBLOCK) != 0; }

void Device::apply_control(const ControlState& next) {
  const bool unplug = control_.plugged && !next.plugged;
  control_ = next;
  if (!unplug) return;
  // Like a USB camera pulled out: every open handle is dead for good, queued frames are
  // gone. The memory stays valid until the program unmaps it, as with a real driver.
  ++generation_;
  streaming_ = false;
  queued_.clear();
  done_.clear();
  read_ready_ = false;
  for (auto& entry : handles_) signal(entry.first);  // wake pollers; they see POLLERR
  changed_.notify_all();
  timer_wake_.notify_all();
}

void Device::refresh_control() {
  ControlState next = control_;
  if (control_file_.poll_changes(next)) apply_control(next);
}

uint32_t Device::frames_made() {
  std::lock_guard<std::mutex> lock(mutex_);
  return sequence_;
}

int Device::control(const char* command) {
  std::lock_guard<std::mutex> lock(mutex_);
  ControlState next = control_;
  if (command == nullptr || !apply_command(command, next)) return -1;
  apply_control(next);
  return 0;
}

int Device::open(int flags) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (handles_.empty()) {
    config_ = EmuConfig::from_environment();
    control_file_.set_path(config_.control_path);
    const bool format_offered = std::find(config_.formats.begin(), config_.formats.end(),
                                          format_.pixelformat) != config_.formats.end();
    if (!format_offered || format_.width == 0) {
      v4l2_format f{};
      f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      f.fmt.pix.pixelformat = config_.formats[0];
      f.fmt.pix.width = static_cast<uint32_t>(config_.sizes[0].first);
      f.fmt.pix.height = static_cast<uint32_t>(config_.sizes[0].second);
      try_fmt(&f);
      format_ = f.fmt.pix;
      fps_ = config_.fps;
    }
  }
  refresh_control();
  if (!control_.plugged) {
    errno = ENOENT;  // the node disappears with the device
    return -1;
  }
  const int fd = eventfd(0, ((flags & O_NONBLOCK) ? EFD_NONBLOCK : 0) | ((flags & O_CLOEXEC) ? EFD_CLOEXEC : 0));
  if (fd < 0) return -1;
  if (fd >= kMaxFds) {
    real().close(fd);
    errno = EMFILE;
    return -1;
  }
  handles_[fd] = Handle{generation_, false};
  set_emulated(fd, true);
  return fd;
}

void Device::free_buffers() {
  if (memory_) real().munmap(memory_, memory_size_);
  if (memfd_ >= 0) real().close(memfd_);
  memory_ = nullptr;
  memory_size_ = 0;
  memfd_ = -1;
  buffers_.clear();
  queued_.clear();
  done_.clear();
  owner_ = -1;
}

int Device::close(int fd) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (owner_ == fd) {
    streaming_ = false;
    stop_timer(lock);
    free_buffers();
  }
  if (reader_ == fd) {
    reader_ = -1;
    read_ready_ = false;
    stop_timer(lock);
  }
  handles_.erase(fd);
  set_emulated(fd, false);
  changed_.notify_all();
  lock.unlock();
  return real().close(fd);
}

void* Device::mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (dead(fd)) {
    errno = ENODEV;
    return MAP_FAILED;
  }
  for (const Buffer& b : buffers_) {
    if (static_cast<off_t>(b.offset) == offset && length <= b.length && memfd_ >= 0)
      return real().mmap(addr, length, prot, flags, memfd_, offset);
  }
  errno = EINVAL;
  return MAP_FAILED;
}

ssize_t Device::read(int fd, void* buf, size_t count) {
  std::unique_lock<std::mutex> lock(mutex_);
  refresh_control();
  if (dead(fd)) {
    errno = ENODEV;
    return -1;
  }
  if (owner_ >= 0 || (reader_ >= 0 && reader_ != fd)) {
    errno = EBUSY;  // streaming I/O and read() exclude each other
    return -1;
  }
  if (reader_ < 0) {
    reader_ = fd;
    start_timer(lock);  // like a driver, read() starts capturing
  }
  while (!read_ready_) {
    if (dead(fd)) {
      errno = ENODEV;
      return -1;
    }
    if (nonblocking(fd)) {
      errno = EAGAIN;
      return -1;
    }
    changed_.wait(lock);
  }
  const size_t n = std::min(count, read_frame_.size());
  std::memcpy(buf, read_frame_.data(), n);
  read_ready_ = false;
  unsignal(fd);
  return static_cast<ssize_t>(n);
}

bool Device::poll_prepare(int fd) {
  std::lock_guard<std::mutex> lock(mutex_);
  refresh_control();
  return dead(fd);
}

short Device::poll_result(int fd, short events, short revents) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (dead(fd)) return POLLERR;
  // vb2 semantics: a buffer owner that is not streaming, or has nothing queued or done,
  // gets POLLERR (waiting would never end).
  if (fd == owner_ && (!streaming_ || (queued_.empty() && done_.empty()))) return POLLERR;
  short out = static_cast<short>(revents & POLLNVAL);
  if (revents & POLLIN) out |= static_cast<short>(events & (POLLIN | POLLRDNORM));
  return out;
}

void Device::start_timer(std::unique_lock<std::mutex>& lock) {
  stop_timer(lock);
  synth_.set_source(config_.source);  // safe: no timer thread runs now
  sequence_ = 0;
  timer_ = std::thread(&Device::timer_loop, this, generation_);
}

void Device::stop_timer(std::unique_lock<std::mutex>& lock) {
  if (!timer_.joinable()) return;
  timer_stop_ = true;
  timer_wake_.notify_all();
  std::thread t = std::move(timer_);
  lock.unlock();  // the thread needs the mutex to finish its tick
  t.join();
  lock.lock();
  timer_stop_ = false;
}

void Device::timer_loop(uint64_t generation) {
  using Clock = std::chrono::steady_clock;
  std::unique_lock<std::mutex> lock(mutex_);
  auto next = Clock::now();
  for (;;) {
    const auto period = std::chrono::nanoseconds(1000000000LL / fps_) + std::chrono::milliseconds(control_.slow_ms);
    next += period;
    if (next < Clock::now() - period) next = Clock::now();  // fell far behind: no burst
    timer_wake_.wait_until(lock, next, [this] { return timer_stop_; });
    if (timer_stop_ || generation != generation_ || (!streaming_ && reader_ < 0)) return;
    refresh_control();  // a test may unplug while the program sits in poll()
    if (generation != generation_ || !control_.plugged) return;
    const uint32_t sequence = sequence_++;
    const v4l2_pix_format format = format_;
    const int corrupt_every = control_.corrupt_every;
    lock.unlock();  // encoding takes milliseconds; keep ioctls responsive meanwhile
    std::vector<uint8_t> bytes = synth_.produce(format.pixelformat, static_cast<int>(format.width),
                                                static_cast<int>(format.height), sequence, corrupt_every);
    lock.lock();
    if (timer_stop_ || generation != generation_) return;
    deliver(bytes, sequence);
  }
}

void Device::deliver(std::vector<uint8_t>& bytes, uint32_t sequence) {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  if (streaming_) {
    if (queued_.empty()) return;  // no buffer to fill: the frame is lost, as in a real driver
    const uint32_t index = queued_.front();
    queued_.pop_front();
    Buffer& b = buffers_[index];
    const size_t n = std::min(bytes.size(), b.length);
    std::memcpy(memory_ + b.offset, bytes.data(), n);
    b.bytesused = static_cast<uint32_t>(n);
    b.sequence = sequence;
    b.timestamp.tv_sec = now.tv_sec;
    b.timestamp.tv_usec = now.tv_nsec / 1000;
    b.state = Buffer::Done;
    done_.push_back(index);
    signal(owner_);
  } else if (reader_ >= 0) {
    read_frame_.swap(bytes);
    read_ready_ = true;
    signal(reader_);
  }
  changed_.notify_all();
}

}  // namespace headcast::v4l2emu
