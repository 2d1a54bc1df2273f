#pragma once
// Every system call the V4L2 source makes goes through this table, so the same source
// code can run against the kernel (or the LD_PRELOAD emulator, which sits behind libc)
// and against an in-process fake in unit tests. Plain function pointers: no state, no
// virtual calls, trivially copyable.
#include <poll.h>
#include <sys/types.h>

#include <cstddef>

namespace headcast::capture {

struct V4l2Syscalls {
  int (*open)(const char* path, int flags);
  int (*close)(int fd);
  int (*ioctl)(int fd, unsigned long request, void* arg);
  void* (*mmap)(void* addr, size_t length, int prot, int flags, int fd, off_t offset);
  int (*munmap)(void* addr, size_t length);
  int (*poll)(struct pollfd* fds, nfds_t nfds, int timeout_ms);
};

// The libc functions (what a real device, or the emulator shim, answers).
const V4l2Syscalls& libc_v4l2_syscalls();

// ioctl that retries on EINTR, as every V4L2 program must (a signal can interrupt a
// blocking ioctl at any time).
int xioctl(const V4l2Syscalls& sys, int fd, unsigned long request, void* arg);

}  // namespace headcast::capture
