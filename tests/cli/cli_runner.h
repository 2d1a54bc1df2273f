#pragma once
// Runs the built `headcast` binary as a user would and captures its exit code, stdout
// and stderr, for the CLI tests.
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

namespace headcast::testing {

inline const std::string kHeadcast = HEADCAST_TEST_BINARY_DIR "/client/headcast";

struct CliResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// `headcast ARGS` (ARGS already shell-quoted where needed); stderr goes through err_file.
inline CliResult run_headcast(const std::string& args, const std::string& err_file) {
  CliResult r;
  FILE* p = popen((shell_quoted(kHeadcast) + " " + args + " 2>" + shell_quoted(err_file)).c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_file);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  return r;
}

}  // namespace headcast::testing
