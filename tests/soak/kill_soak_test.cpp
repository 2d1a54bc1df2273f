// Fault: headcastd killed with SIGKILL at random points (while it writes finished avatars
// to --out-dir every ~2 s), then started again on the same folder. After each restart no
// temp file of a write is left and every .glb in the folder is complete and well formed.
// 5 kills here, 30 with HEADCAST_SOAK_FULL=1.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "tests/e2e/e2e_support.h"
#include "tests/soak/soak_support.h"

namespace headcast::e2e {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// "" when `path` is a complete glTF 2.0 binary with a JSON chunk that parses; else why not.
std::string glb_problem(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), {});
  auto u32 = [&](size_t at) {
    uint32_t v = 0;
    std::memcpy(&v, b.data() + at, 4);
    return v;
  };
  if (b.size() < 28) return "shorter than a GLB header";
  if (u32(0) != 0x46546C67u || u32(4) != 2) return "no glTF 2 magic";
  if (u32(8) != b.size())
    return "length field " + std::to_string(u32(8)) + " != file size " + std::to_string(b.size());
  const uint32_t json_len = u32(12);
  if (u32(16) != 0x4E4F534Au || 20 + uint64_t(json_len) + 8 > b.size()) return "bad JSON chunk";
  const auto j = nlohmann::json::parse(b.begin() + 20, b.begin() + 20 + json_len, nullptr, false);
  if (j.is_discarded() || !j.contains("meshes")) return "JSON chunk does not parse";
  const size_t bin_at = 20 + json_len;
  if (u32(bin_at + 4) != 0x004E4942u || bin_at + 8 + uint64_t(u32(bin_at)) != b.size())
    return "bad BIN chunk";
  return "";
}

pid_t start_daemon(const std::string& out, const std::string& log) {
  const std::string bin = std::string(HEADCAST_TEST_BINARY_DIR) + "/service/headcastd";
  const std::string source = "file:" + head_turn_clip() + "?realtime=1&loop=1";
  const pid_t pid = fork();
  if (pid == 0) {
    freopen(log.c_str(), "a", stderr);
    freopen("/dev/null", "w", stdout);
    execl(bin.c_str(), bin.c_str(), "--source", source.c_str(), "--listen", "127.0.0.1:0", "--db",
          small_db_path().c_str(), "--out-dir", out.c_str(), "--gone-timeout", "0.4",
          "--texture-size", "256", static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

size_t count_in_log(const std::string& log, const std::string& what) {
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(Soak, SigkillAtRandomPointsLeavesNoPartialFileAndNoCorruptGlb) {
  const std::string out = scratch_dir() + "/kill_out", log = scratch_dir() + "/kill.log";
  fs::create_directories(out);
  std::mt19937 rng(13);
  const int kills = soak::full() ? 30 : 5;
  size_t glbs_checked = 0;
  for (int i = 0; i <= kills; ++i) {
    const size_t started_before = count_in_log(log, "listening on");
    const pid_t pid = start_daemon(out, log);
    ASSERT_GT(pid, 0);
    // Running (it logged "listening"): the start-up clean-up is done.
    for (int k = 0; k < 600 && count_in_log(log, "listening on") == started_before; ++k)
      std::this_thread::sleep_for(50ms);
    ASSERT_GT(count_in_log(log, "listening on"), started_before)
        << "headcastd did not start; see " << log;
    for (const auto& e : fs::directory_iterator(out)) {
      const std::string name = e.path().filename().string();
      EXPECT_EQ(name.find(".tmp."), std::string::npos)
          << "a partial file survived the restart: " << name;
      if (e.path().extension() == ".glb") {
        EXPECT_EQ(glb_problem(e.path()), "") << name;
        ++glbs_checked;
      }
    }
    if (i == kills) {
      kill(pid, SIGTERM);
    } else {
      // A random point in the next 1-4 s: sessions end and are written every ~2 s.
      std::this_thread::sleep_for(std::chrono::milliseconds(1000 + rng() % 3000));
      kill(pid, SIGKILL);
    }
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
  }
  const size_t written = count_in_log(log, ": wrote ");
  std::printf(
      "soak kill: %d SIGKILLs, %zu avatars written, %zu GLB checks, %zu temp files removed at "
      "start-up\n",
      kills, written, glbs_checked, count_in_log(log, "left by a write that was killed"));
  EXPECT_GT(written, 0u) << "no avatar was ever written: the test tested nothing";
}

}  // namespace
}  // namespace headcast::e2e
