#include "core/common/paths.h"

#include <cstdlib>

#ifndef HEADCAST_DEFAULT_DATA_DIR
#define HEADCAST_DEFAULT_DATA_DIR "data"
#endif

namespace headcast {

std::string data_dir() {
  const char* env = std::getenv("HEADCAST_DATA_DIR");
  if (env != nullptr && *env != '\0') return env;
  return HEADCAST_DEFAULT_DATA_DIR;
}

std::string data_path(const std::string& relative) { return data_dir() + "/" + relative; }

}  // namespace headcast
