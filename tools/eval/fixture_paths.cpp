#include "tools/eval/fixture_paths.h"

#include <cstdlib>

namespace headcast::eval {

std::string fixture_dir() {
  const char* env = std::getenv("HEADCAST_EVAL_FIXTURES");
  return env && *env ? env : HEADCAST_EVAL_FIXTURE_DIR;
}

std::string fixture_path(const std::string& relative) { return fixture_dir() + "/" + relative; }

}  // namespace headcast::eval
