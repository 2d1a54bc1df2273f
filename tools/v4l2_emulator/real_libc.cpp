#include "real_libc.h"

#include <dlfcn.h>

#include <atomic>

namespace headcast::v4l2emu {
namespace {

RealLibc g_real{};
std::atomic<bool> g_resolved{false};

template <typename T>
void resolve(T& slot, const char* name) {
  slot = reinterpret_cast<T>(dlsym(RTLD_NEXT, name));
}

void resolve_all() {
  // Several threads may race here; they all store the same values, so that is harmless.
  resolve(g_real.open, "open");
  resolve(g_real.open64, "open64");
  resolve(g_real.openat, "openat");
  resolve(g_real.openat64, "openat64");
  resolve(g_real.close, "close");
  resolve(g_real.ioctl, "ioctl");
  resolve(g_real.mmap, "mmap");
  resolve(g_real.mmap64, "mmap64");
  resolve(g_real.munmap, "munmap");
  resolve(g_real.poll, "poll");
  resolve(g_real.ppoll, "ppoll");
  resolve(g_real.read, "read");
  resolve(g_real.syscall, "syscall");
  g_resolved.store(true, std::memory_order_release);
}

__attribute__((constructor)) void resolve_at_load() { resolve_all(); }

}  // namespace

const RealLibc& real() {
  if (!g_resolved.load(std::memory_order_acquire)) resolve_all();
  return g_real;
}

}  // namespace headcast::v4l2emu
