#pragma once
// --out-dir: where finished avatars go as <session>.glb. A disk that is full or read-only
// must never stop reconstruction, so a write that fails is logged, counted and retried
// with back-off on the store's own thread while the pipeline goes on. The folder keeps at
// most max_files avatars and max_bytes bytes (0: no limit), removing the oldest first.
// At start-up the temp files of a write that was killed (<session>.glb.tmp.<pid>, see
// write_file_atomic) are removed: the rename never happened, so they are never complete.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "service/daemon_stats.h"

namespace headcast::service {

struct AvatarStoreConfig {
  std::string dir;         // empty: nothing is written
  size_t max_files = 0;    // 0: unlimited
  uint64_t max_bytes = 0;  // 0: unlimited
  std::chrono::milliseconds retry_initial{500}, retry_max{30000};
  size_t max_pending =
      16;  // finished avatars waiting for a disk that fails; older ones are dropped
};

class AvatarStore {
 public:
  using Written = std::function<void(const std::string& session, const std::string& path)>;

  // Removes stale temp files in config.dir (counted in stats.temp_files_removed).
  AvatarStore(AvatarStoreConfig config, DaemonStats& stats);
  ~AvatarStore();  // stop(): the pending writes get one last try

  bool enabled() const { return !config_.dir.empty(); }
  // Writes `glb` as <dir>/<session>.glb now; returns the path, or "" when the write
  // failed (it is then retried in the background and `written` is called on success).
  std::string save(const std::string& session, std::shared_ptr<const std::vector<uint8_t>> glb,
                   Written written);
  // One last attempt at each pending write, then the retry thread ends. Idempotent.
  void stop();

  size_t pending() const;
  const std::string& dir() const { return config_.dir; }

  // The retention rule by itself (also for tests): removes the oldest *.glb files of
  // `dir` (by modification time, then name) until at most max_files remain and their
  // sizes add up to at most max_bytes; `keep` is never removed. Returns the count removed.
  static size_t prune(const std::string& dir, size_t max_files, uint64_t max_bytes,
                      const std::string& keep);
  // Removes <name>.glb.tmp.<pid> files whose writer is not running; returns the count.
  static size_t remove_stale_temp_files(const std::string& dir);

 private:
  struct Pending {
    std::string session;
    std::shared_ptr<const std::vector<uint8_t>> glb;
    Written written;
  };
  bool write(const Pending& p, std::string& path, std::string& error);
  void retry_loop();

  AvatarStoreConfig config_;
  DaemonStats& stats_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Pending> pending_;
  bool stop_ = false;
  std::thread retry_thread_;
};

}  // namespace headcast::service
