// Soak: 100 concurrent GetAvatar calls for one finished avatar, in bursts, against the real
// headcastd as its own process (so its resident memory is the daemon's, not the callers').
// Resident memory must not grow with the number of callers as it would if each call held
// the GLB (100 copies of a multi-megabyte file), and must not grow from burst to burst.
// 3 bursts here (CI), 30 with HEADCAST_SOAK_FULL=1. The per-host limit is raised to 100:
// loopback is one host, and the point is what 100 callers cost (tests/e2e covers the limit).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <thread>

#include "tests/e2e/daemon_process.h"
#include "tests/e2e/e2e_support.h"
#include "tests/soak/soak_support.h"

namespace headcast::e2e {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr int kCallers = 100;

double rss_mib_of(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/statm");
  uint64_t size = 0, resident = 0;
  in >> size >> resident;
  return static_cast<double>(resident) * 4096.0 / (1024.0 * 1024.0);
}

// One GetAvatar call read to its end; returns the bytes received (0 on failure).
uint64_t fetch(int port, const std::string& session) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 120s);
  v1::GetAvatarRequest req;
  req.set_session_id(session);
  auto reader = stub(port)->GetAvatar(&ctx, req);
  uint64_t bytes = 0;
  for (v1::AvatarChunk chunk; reader->Read(&chunk);) bytes += chunk.data().size();
  return reader->Finish().ok() ? bytes : 0;
}

TEST(Soak, HundredConcurrentGetAvatarCallsStreamFromTheFileWithoutGrowingMemory) {
  const int bursts = soak::full() ? 30 : 3;
  const std::string out_dir = scratch_dir() + "/burst_avatars";
  DaemonProcess d({"--source", "file:" + head_turn_clip() + "?realtime=1", "--listen",
                   "127.0.0.1:0", "--db", small_db_path(), "--out-dir", out_dir, "--gone-timeout",
                   std::to_string(kTestGoneTimeoutS), "--max-get-avatar-per-peer",
                   std::to_string(kCallers)});
  ASSERT_TRUE(d.wait_listening(60s)) << d.err();
  // The clip plays once: one session, whose avatar is written (renamed into place whole)
  // when the person leaves; the daemon is then idle but for the calls below.
  std::string glb;
  for (int i = 0; i < 1200 && glb.empty(); ++i) {
    if (fs::exists(out_dir))
      for (const auto& e : fs::directory_iterator(out_dir))
        if (e.path().extension() == ".glb") glb = e.path().string();
    if (glb.empty()) std::this_thread::sleep_for(100ms);
  }
  ASSERT_FALSE(glb.empty()) << "no avatar was written to " << out_dir << "\n" << d.err();
  const std::string session = fs::path(glb).stem().string();
  const uint64_t glb_size = fs::file_size(glb);
  const double glb_mib = static_cast<double>(glb_size) / (1024.0 * 1024.0);
  const int port = d.port();
  const auto rss = [&] { return rss_mib_of(d.pid()); };

  const double rss_idle = rss();
  double rss_peak = rss_idle;
  std::vector<double> rss_after;  // after each burst
  for (int b = 0; b < bursts; ++b) {
    std::atomic<int> ready{0};
    std::atomic<bool> go{false}, done{false};
    std::vector<uint64_t> got(kCallers, 0);
    std::vector<std::thread> callers;
    for (int i = 0; i < kCallers; ++i)
      callers.emplace_back([&, i] {
        ++ready;
        while (!go) std::this_thread::yield();
        got[i] = fetch(port, session);
      });
    std::thread sampler([&] {
      while (!done) {
        rss_peak = std::max(rss_peak, rss());
        std::this_thread::sleep_for(5ms);
      }
    });
    while (ready < kCallers) std::this_thread::yield();
    go = true;
    for (auto& t : callers) t.join();
    done = true;
    sampler.join();
    for (int i = 0; i < kCallers; ++i)
      ASSERT_EQ(got[i], glb_size) << "caller " << i << " of burst " << b << " got a partial avatar";
    rss_after.push_back(rss());
  }
  // The first third of the bursts warms gRPC's thread pool and the allocator's arenas up;
  // after that, memory must stay flat.
  const double rss_after_warmup = rss_after[std::max(1, bursts / 3) - 1];
  const double rss_after_last = rss_after.back();
  std::string trend;
  for (double r : rss_after) trend += " " + std::to_string(static_cast<int>(r));
  std::printf(
      "soak get_avatar: %d bursts of %d concurrent calls for a %.1f MiB avatar; rss %.1f MiB "
      "idle, peak %.1f MiB (+%.1f MiB, %.2f avatar copies), %.1f MiB after the warm-up bursts, "
      "%.1f MiB after the last; after each burst (MiB):%s\n",
      bursts, kCallers, glb_mib, rss_idle, rss_peak, rss_peak - rss_idle,
      (rss_peak - rss_idle) / glb_mib, rss_after_warmup, rss_after_last, trend.c_str());
  // Measured 2026-12-17: without the transfer gate 100 callers cost +175 MiB (30 avatar
  // copies, ~1.75 MiB per sending call); with it (8 at once) +66-84 MiB; with two malloc
  // arenas as well (service/main.cpp) +2 MiB. 20 copies' worth fails the ungated daemon.
  EXPECT_LT(rss_peak - rss_idle, 0.20 * kCallers * glb_mib)
      << "100 concurrent GetAvatar calls cost more memory than the transfer gate allows";
  EXPECT_LE(rss_after_last, rss_after_warmup * 1.10) << "memory grew from burst to burst";
}

}  // namespace
}  // namespace headcast::e2e
