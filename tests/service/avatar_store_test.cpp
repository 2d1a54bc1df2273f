// --out-dir: stale temp files of a killed write are removed at start-up, retention keeps
// at most N files / M bytes removing the oldest first, and a failing write is retried.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "service/avatar_store.h"

namespace headcast::service {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

struct Dir {
  fs::path path =
      fs::temp_directory_path() / ("headcast_store_" + std::to_string(::getpid()) + "_" +
                                   std::to_string(reinterpret_cast<uintptr_t>(this)));
  Dir() { fs::create_directories(path); }
  ~Dir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

void write(const std::string& path, size_t bytes, int age_s) {
  std::ofstream(path, std::ios::binary) << std::string(bytes, 'x');
  fs::last_write_time(path, fs::file_time_type::clock::now() - std::chrono::seconds(age_s));
}

pid_t dead_pid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  waitpid(child, nullptr, 0);
  return child;  // reaped: no process has this id (until the kernel reuses it)
}

TEST(AvatarStore, RemovesTheTempFilesOfAKilledWriteAtStartUp) {
  Dir d;
  const std::string dead = d.file("20261217-120000-1.glb.tmp." + std::to_string(dead_pid()));
  const std::string own = d.file("20261217-120000-2.glb.tmp." + std::to_string(::getpid()));
  const std::string alive = d.file("20261217-120000-3.glb.tmp.1");  // pid 1 runs: another writer
  const std::string finished = d.file("20261217-120000-4.glb");
  for (const auto& p : {dead, own, alive, finished}) write(p, 10, 0);
  DaemonStats stats;
  AvatarStore store(AvatarStoreConfig{d.path.string()}, stats);
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_FALSE(fs::exists(own));
  EXPECT_TRUE(fs::exists(alive)) << "a writer that still runs keeps its file";
  EXPECT_TRUE(fs::exists(finished));
  EXPECT_EQ(stats.temp_files_removed.load(), 2u);
}

TEST(AvatarStore, RetentionRemovesTheOldestFirstByCountAndByBytes) {
  Dir d;
  write(d.file("a.glb"), 100, 400);  // oldest
  write(d.file("b.glb"), 100, 300);
  write(d.file("c.glb"), 100, 200);
  write(d.file("d.glb"), 100, 100);
  write(d.file("notes.txt"), 1000, 500);  // not an avatar: never touched
  EXPECT_EQ(AvatarStore::prune(d.path.string(), 3, 0, d.file("d.glb")), 1u);
  EXPECT_FALSE(fs::exists(d.file("a.glb")));
  EXPECT_TRUE(fs::exists(d.file("b.glb")));
  EXPECT_EQ(AvatarStore::prune(d.path.string(), 0, 150, d.file("d.glb")), 2u);
  EXPECT_FALSE(fs::exists(d.file("b.glb")));
  EXPECT_FALSE(fs::exists(d.file("c.glb")));
  EXPECT_TRUE(fs::exists(d.file("d.glb")));
  EXPECT_TRUE(fs::exists(d.file("notes.txt")));
  // The file just written is kept even when it alone is over the byte limit.
  EXPECT_EQ(AvatarStore::prune(d.path.string(), 0, 10, d.file("d.glb")), 0u);
  EXPECT_TRUE(fs::exists(d.file("d.glb")));
}

TEST(AvatarStore, SavesApplyTheRetentionLimits) {
  Dir d;
  DaemonStats stats;
  AvatarStoreConfig c{d.path.string()};
  c.max_files = 2;
  AvatarStore store(c, stats);
  auto glb = std::make_shared<const std::vector<uint8_t>>(1000, 7);
  for (const char* s : {"s1", "s2", "s3"}) {
    EXPECT_FALSE(store.save(s, glb, {}).empty());
    // Distinct modification times, oldest first (the file system's clock may be coarse).
    fs::last_write_time(d.file(std::string(s) + ".glb"),
                        fs::file_time_type::clock::now() - std::chrono::seconds(10 - (s[1] - '0')));
  }
  EXPECT_FALSE(fs::exists(d.file("s1.glb")));
  EXPECT_TRUE(fs::exists(d.file("s2.glb")));
  EXPECT_TRUE(fs::exists(d.file("s3.glb")));
  EXPECT_EQ(stats.avatars_written.load(), 3u);
  EXPECT_EQ(stats.avatars_pruned.load(), 1u);
}

TEST(AvatarStore, AFailedWriteIsCountedAndRetriedUntilTheDiskWorksAgain) {
  Dir d;
  const std::string blocked = d.file("blocked");
  std::ofstream(blocked) << "a file where the folder should be";
  DaemonStats stats;
  AvatarStoreConfig c{blocked + "/out"};
  c.retry_initial = 10ms;
  c.retry_max = 50ms;
  AvatarStore store(c, stats);
  std::atomic<bool> written{false};
  std::string written_path;
  auto glb = std::make_shared<const std::vector<uint8_t>>(1000, 7);
  EXPECT_EQ(store.save("s1", glb,
                       [&](const std::string&, const std::string& p) {
                         written_path = p;
                         written = true;
                       }),
            "");
  EXPECT_GE(stats.avatar_writes_failed.load(), 1u);
  EXPECT_EQ(store.pending(), 1u);
  const auto end = std::chrono::steady_clock::now() + 30s;
  while (stats.avatar_writes_failed.load() < 3 && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(5ms);
  EXPECT_GE(stats.avatar_writes_failed.load(), 3u) << "retried in the background";
  fs::remove(blocked);  // the operator frees the disk
  while (!written && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(5ms);
  ASSERT_TRUE(written);
  EXPECT_EQ(written_path, blocked + "/out/s1.glb");
  EXPECT_EQ(fs::file_size(written_path), 1000u);
  EXPECT_EQ(store.pending(), 0u);
}

}  // namespace
}  // namespace headcast::service
