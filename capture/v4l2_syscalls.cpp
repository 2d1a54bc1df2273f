#include "capture/v4l2_syscalls.h"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>

namespace headcast::capture {
namespace {

int libc_open(const char* path, int flags) { return ::open(path, flags | O_CLOEXEC); }
int libc_close(int fd) { return ::close(fd); }
int libc_ioctl(int fd, unsigned long request, void* arg) { return ::ioctl(fd, request, arg); }
void* libc_mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset) {
  return ::mmap(addr, length, prot, flags, fd, offset);
}
int libc_munmap(void* addr, size_t length) { return ::munmap(addr, length); }
int libc_poll(struct pollfd* fds, nfds_t nfds, int timeout_ms) { return ::poll(fds, nfds, timeout_ms); }

}  // namespace

const V4l2Syscalls& libc_v4l2_syscalls() {
  static const V4l2Syscalls table{libc_open, libc_close, libc_ioctl, libc_mmap, libc_munmap, libc_poll};
  return table;
}

int xioctl(const V4l2Syscalls& sys, int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = sys.ioctl(fd, request, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

}  // namespace headcast::capture
