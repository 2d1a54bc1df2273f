#pragma once
// Big texture buffers (a 2048 x 2048 BGR texture is 12 MB) that are cheap to touch.
//
// Each fresh 4 KiB page costs a page fault on first write; on the machines we measured
// (docs/TEXTURE.md) that is ~10 us, ~40 ms for 16 MB: more than all the texturing work.
// Asking for transparent huge pages (madvise, honoured where THP is "madvise" or
// "always") turns 4096 faults into 8. Elsewhere this is a plain cv::Mat::create.
#include <opencv2/core.hpp>

namespace headcast {

// m.create(rows, cols, type), plus the huge-page advice if a new buffer of at least
// 4 MB was allocated. Contents are undefined, as with create().
void create_large(cv::Mat& m, int rows, int cols, int type);

}  // namespace headcast
