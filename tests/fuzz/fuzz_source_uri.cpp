// libFuzzer: the frame-source URI parser (capture/source_uri.h) and its typed getters.
// Any string must parse or be refused with headcast::Error; nothing else may escape.
#include <cstddef>
#include <cstdint>
#include <string>

#include "capture/source_uri.h"
#include "core/common/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace headcast::capture;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const SourceUri uri = parse_source_uri(text);
    UriParams p(uri);
    p.get_int("width", 640, 16, 16384);
    p.get_int("fps", 30, 1, 1000);
    p.get_bool("loop", false);
    p.get_choice("format", "mjpeg", {"mjpeg", "yuyv"});
    p.finish();
  } catch (const headcast::Error&) {
  }
  return 0;
}
