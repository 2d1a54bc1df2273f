#pragma once
// Runs the built `headcast` binary as a user would and captures its exit code, stdout
// and stderr, for the CLI tests.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace headcast::testing {

inline const std::string kHeadcast = HEADCAST_TEST_BINARY_DIR "/client/headcast";
// One head database for all CLI tests that need one (built by the first; the cache is
// written atomically, so concurrent builders cannot corrupt it).
inline const std::string kTestDb = HEADCAST_TEST_BINARY_DIR "/test-cache/heads-217.hcdb";

// A fresh folder for one test (suite) under the system's temp dir, named after it and the
// process (CTest runs tests in parallel processes); also makes kTestDb's folder.
inline std::filesystem::path make_test_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::filesystem::create_directories(std::filesystem::path(kTestDb).parent_path());
  return dir;
}

// The JSON chunk of a GLB file (checks the magic); null if the file is not a GLB.
inline nlohmann::json glb_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> b((std::istreambuf_iterator<char>(in)), {});
  if (b.size() < 20 || std::memcmp(b.data(), "glTF", 4) != 0) return nullptr;
  uint32_t json_len = 0;
  std::memcpy(&json_len, b.data() + 12, 4);
  if (20 + size_t(json_len) > b.size()) return nullptr;
  return nlohmann::json::parse(std::string(b.data() + 20, json_len));
}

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
