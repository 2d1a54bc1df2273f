#pragma once
// The main() of a command-line tool: runs it, and turns any exception into one line on
// stderr ("<tool>: <what>") and exit status 1, so bad input never ends in a crash.
#include <cstdio>
#include <exception>

namespace headcast {

template <class Run>
int tool_main(const char* tool, Run&& run) {
  try {
    run();
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
    return 1;
  }
}

}  // namespace headcast
