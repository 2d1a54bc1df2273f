#pragma once
// The functions the shim interposes, as libc implements them (found with
// dlsym(RTLD_NEXT)). The emulator's own I/O (control file, eventfds, memfds) goes through
// these so that it never re-enters its own interposers.
#include <poll.h>
#include <signal.h>
#include <sys/types.h>
#include <time.h>

#include <cstddef>

namespace headcast::v4l2emu {

struct RealLibc {
  int (*open)(const char*, int, ...);
  int (*open64)(const char*, int, ...);
  int (*openat)(int, const char*, int, ...);
  int (*openat64)(int, const char*, int, ...);
  int (*close)(int);
  int (*ioctl)(int, unsigned long, ...);
  void* (*mmap)(void*, size_t, int, int, int, off_t);
  void* (*mmap64)(void*, size_t, int, int, int, off_t);
  int (*munmap)(void*, size_t);
  int (*poll)(struct pollfd*, nfds_t, int);
  int (*ppoll)(struct pollfd*, nfds_t, const struct timespec*, const sigset_t*);
  ssize_t (*read)(int, void*, size_t);
  long (*syscall)(long, ...);
};

// Resolved on first use and by the library constructor. Deliberately not a function-local
// static: its guard could call syscall(SYS_futex), which this shim interposes.
const RealLibc& real();

}  // namespace headcast::v4l2emu
