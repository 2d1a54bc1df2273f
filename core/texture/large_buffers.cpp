#include "core/texture/large_buffers.h"

#include <cstdint>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace headcast {

void create_large(cv::Mat& m, int rows, int cols, int type) {
  const uchar* before = m.data;
  m.create(rows, cols, type);
#if defined(MADV_HUGEPAGE)
  const size_t bytes = m.total() * m.elemSize();
  if (m.data == before || bytes < (size_t{4} << 20)) return;
  // The advice applies to whole 2 MB-aligned stretches inside the buffer.
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(m.data) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(m.data) + bytes) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#endif
}

}  // namespace headcast
