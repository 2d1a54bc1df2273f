// The LD_PRELOAD entry points. Each one checks, without locking, whether its fd (or path)
// is the emulated camera and otherwise goes straight to libc, so the host program (a
// gtest binary writing its XML, FFmpeg reading files) is unaffected.
//
// syscall() is interposed too because libv4l2 (and some other V4L2 code) bypasses the
// libc wrappers with syscall(SYS_ioctl, ...) and friends.
#include <fcntl.h>
#include <poll.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstring>
#include <string>
#include <vector>

#include "emu_device.h"
#include "real_libc.h"

using headcast::v4l2emu::Device;
using headcast::v4l2emu::is_emulated_fd;
using headcast::v4l2emu::real;

namespace {

bool is_device_path(const char* path) {
  return path != nullptr && path[0] == '/' && headcast::v4l2emu::emulated_device_path() == path;
}

mode_t mode_arg(int flags, va_list ap) {
  return (flags & O_CREAT) || (flags & O_TMPFILE) == O_TMPFILE ? static_cast<mode_t>(va_arg(ap, int)) : 0;
}

// Emulated fds get V4L2 poll semantics (POLLERR when unplugged, POLLIN only); the real
// poll() on their eventfds does the waiting, together with every other fd in the set.
template <typename RealPoll>
int emulated_poll(struct pollfd* fds, nfds_t n, bool wait, RealPoll&& real_poll) {
  bool any = false, dead = false;
  std::vector<short> asked(n);
  for (nfds_t i = 0; i < n; ++i) {
    asked[i] = fds[i].events;
    if (!is_emulated_fd(fds[i].fd)) continue;
    any = true;
    dead |= Device::instance().poll_prepare(fds[i].fd);
    fds[i].events = static_cast<short>(fds[i].events & ~(POLLOUT | POLLWRNORM));  // never writable
  }
  if (!any) return real_poll(wait);
  const int r = real_poll(wait && !dead);
  int ready = 0;
  for (nfds_t i = 0; i < n; ++i) {
    fds[i].events = asked[i];
    if (r >= 0 && is_emulated_fd(fds[i].fd))
      fds[i].revents = Device::instance().poll_result(fds[i].fd, asked[i], fds[i].revents);
    if (r >= 0 && fds[i].revents) ++ready;
  }
  return r < 0 ? r : ready;
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) int headcast_v4l2_emu_control(const char* command) {
  return Device::instance().control(command);
}

__attribute__((visibility("default"))) unsigned headcast_v4l2_emu_frames_made() {
  return Device::instance().frames_made();
}

__attribute__((visibility("default"))) int open(const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const mode_t mode = mode_arg(flags, ap);
  va_end(ap);
  if (is_device_path(path)) return Device::instance().open(flags);
  return real().open(path, flags, mode);
}

__attribute__((visibility("default"))) int open64(const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const mode_t mode = mode_arg(flags, ap);
  va_end(ap);
  if (is_device_path(path)) return Device::instance().open(flags);
  return real().open64(path, flags, mode);
}

__attribute__((visibility("default"))) int openat(int dirfd, const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const mode_t mode = mode_arg(flags, ap);
  va_end(ap);
  if (is_device_path(path)) return Device::instance().open(flags);
  return real().openat(dirfd, path, flags, mode);
}

__attribute__((visibility("default"))) int openat64(int dirfd, const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const mode_t mode = mode_arg(flags, ap);
  va_end(ap);
  if (is_device_path(path)) return Device::instance().open(flags);
  return real().openat64(dirfd, path, flags, mode);
}

// The _FORTIFY_SOURCE entry points that programs built with it call instead.
__attribute__((visibility("default"))) int __open_2(const char* path, int flags) { return open(path, flags); }
__attribute__((visibility("default"))) int __open64_2(const char* path, int flags) { return open64(path, flags); }
__attribute__((visibility("default"))) int __openat_2(int dirfd, const char* path, int flags) {
  return openat(dirfd, path, flags);
}

__attribute__((visibility("default"))) int close(int fd) {
  if (is_emulated_fd(fd)) return Device::instance().close(fd);
  return real().close(fd);
}

__attribute__((visibility("default"))) int ioctl(int fd, unsigned long request, ...) {
  va_list ap;
  va_start(ap, request);
  void* arg = va_arg(ap, void*);
  va_end(ap);
  if (is_emulated_fd(fd)) return Device::instance().ioctl(fd, request, arg);
  return real().ioctl(fd, request, arg);
}

__attribute__((visibility("default"))) void* mmap(void* addr, size_t length, int prot, int flags, int fd,
                                                  off_t offset) {
  if (is_emulated_fd(fd)) return Device::instance().mmap(addr, length, prot, flags, fd, offset);
  return real().mmap(addr, length, prot, flags, fd, offset);
}

__attribute__((visibility("default"))) void* mmap64(void* addr, size_t length, int prot, int flags, int fd,
                                                    off_t offset) {
  if (is_emulated_fd(fd)) return Device::instance().mmap(addr, length, prot, flags, fd, offset);
  return real().mmap64(addr, length, prot, flags, fd, offset);
}

// Buffers are ordinary shared mappings of the device's memfd: unmapping needs nothing
// special, but the symbol is here so the whole mmap family is visibly covered.
__attribute__((visibility("default"))) int munmap(void* addr, size_t length) { return real().munmap(addr, length); }

__attribute__((visibility("default"))) ssize_t read(int fd, void* buf, size_t count) {
  if (is_emulated_fd(fd)) return Device::instance().read(fd, buf, count);
  return real().read(fd, buf, count);
}

__attribute__((visibility("default"))) ssize_t __read_chk(int fd, void* buf, size_t count, size_t) {
  return read(fd, buf, count);
}

__attribute__((visibility("default"))) int poll(struct pollfd* fds, nfds_t n, int timeout) {
  if (!headcast::v4l2emu::any_emulated_fd()) return real().poll(fds, n, timeout);
  return emulated_poll(fds, n, timeout != 0, [&](bool wait) { return real().poll(fds, n, wait ? timeout : 0); });
}

__attribute__((visibility("default"))) int __poll_chk(struct pollfd* fds, nfds_t n, int timeout, size_t) {
  return poll(fds, n, timeout);
}

__attribute__((visibility("default"))) int ppoll(struct pollfd* fds, nfds_t n, const struct timespec* timeout,
                                                 const sigset_t* mask) {
  if (!headcast::v4l2emu::any_emulated_fd()) return real().ppoll(fds, n, timeout, mask);
  const bool zero = timeout && timeout->tv_sec == 0 && timeout->tv_nsec == 0;
  return emulated_poll(fds, n, !zero, [&](bool wait) {
    static const timespec kNow{0, 0};
    return real().ppoll(fds, n, wait ? timeout : &kNow, mask);
  });
}

__attribute__((visibility("default"))) long syscall(long number, ...) {
  va_list ap;
  va_start(ap, number);
  long a[6];
  for (long& x : a) x = va_arg(ap, long);
  va_end(ap);
  // Only the calls V4L2 code makes are inspected; the rest (futex, gettid, ...) pass on.
  auto ret = [](long r) { return r; };
  switch (number) {
    case SYS_open:
      if (is_device_path(reinterpret_cast<const char*>(a[0])))
        return ret(Device::instance().open(static_cast<int>(a[1])));
      break;
    case SYS_openat:
      if (is_device_path(reinterpret_cast<const char*>(a[1])))
        return ret(Device::instance().open(static_cast<int>(a[2])));
      break;
    case SYS_close:
      if (is_emulated_fd(static_cast<int>(a[0]))) return ret(Device::instance().close(static_cast<int>(a[0])));
      break;
    case SYS_ioctl:
      if (is_emulated_fd(static_cast<int>(a[0])))
        return ret(Device::instance().ioctl(static_cast<int>(a[0]), static_cast<unsigned long>(a[1]),
                                            reinterpret_cast<void*>(a[2])));
      break;
    case SYS_mmap:
      if (is_emulated_fd(static_cast<int>(a[4]))) {
        void* p = Device::instance().mmap(reinterpret_cast<void*>(a[0]), static_cast<size_t>(a[1]),
                                          static_cast<int>(a[2]), static_cast<int>(a[3]), static_cast<int>(a[4]),
                                          static_cast<off_t>(a[5]));
        return reinterpret_cast<long>(p);  // MAP_FAILED is -1 with errno set: the syscall() convention
      }
      break;
    case SYS_read:
      if (is_emulated_fd(static_cast<int>(a[0])))
        return Device::instance().read(static_cast<int>(a[0]), reinterpret_cast<void*>(a[1]),
                                       static_cast<size_t>(a[2]));
      break;
    case SYS_poll:
      if (headcast::v4l2emu::any_emulated_fd())
        return poll(reinterpret_cast<struct pollfd*>(a[0]), static_cast<nfds_t>(a[1]), static_cast<int>(a[2]));
      break;
    default:
      break;
  }
  return real().syscall(number, a[0], a[1], a[2], a[3], a[4], a[5]);
}

}  // extern "C"
