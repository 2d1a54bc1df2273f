// libFuzzer: the daemon's JSON config file parser (service/daemon_config.h). Any file must
// either merge or be refused with headcast::Error naming the problem; nothing else may
// escape (a nlohmann::json exception reaching main() would be a crash at start-up).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "core/common/error.h"
#include "service/daemon_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path =
      "/tmp/headcast_fuzz_config_" + std::to_string(::getpid()) + ".json";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  headcast::service::DaemonConfig c;
  try {
    c.merge_json_file(path);
    c.check();
  } catch (const headcast::Error&) {
  }
  return 0;
}
