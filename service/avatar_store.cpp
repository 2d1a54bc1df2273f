#include "service/avatar_store.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>

#include "core/common/binary_io.h"
#include "service/log.h"

namespace headcast::service {

namespace fs = std::filesystem;

size_t AvatarStore::remove_stale_temp_files(const std::string& dir) {
  size_t removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const size_t mark = name.find(".glb.tmp.");
    if (mark == std::string::npos) continue;
    const std::string pid_text = name.substr(mark + 9);
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const long pid = std::strtol(pid_text.c_str(), nullptr, 10);
    // A writer that still runs (another headcastd sharing the folder) keeps its file.
    if (pid != ::getpid() && pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM))
      continue;
    std::error_code rm;
    if (fs::remove(it->path(), rm)) {
      ++removed;
      HC_LOG_INFO("removed %s, left by a write that was killed", it->path().c_str());
    }
  }
  return removed;
}

size_t AvatarStore::prune(const std::string& dir, size_t max_files, uint64_t max_bytes,
                          const std::string& keep) {
  if (max_files == 0 && max_bytes == 0) return 0;
  struct Entry {
    fs::file_time_type time;
    std::string path;
    uint64_t bytes;
  };
  std::vector<Entry> glbs;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code e;
    if (it->path().extension() != ".glb" || !it->is_regular_file(e)) continue;
    glbs.push_back(
        {it->last_write_time(e), it->path().string(), static_cast<uint64_t>(it->file_size(e))});
  }
  std::sort(glbs.begin(), glbs.end(), [](const Entry& a, const Entry& b) {
    return a.time != b.time ? a.time < b.time : a.path < b.path;
  });
  uint64_t total = 0;
  for (const Entry& e : glbs) total += e.bytes;
  size_t count = glbs.size(), removed = 0;
  for (const Entry& e : glbs) {
    const bool over =
        (max_files != 0 && count > max_files) || (max_bytes != 0 && total > max_bytes);
    if (!over) break;
    if (fs::path(e.path) == fs::path(keep)) continue;
    std::error_code rm;
    if (!fs::remove(e.path, rm)) continue;
    --count;
    total -= e.bytes;
    ++removed;
    HC_LOG_INFO("out-dir retention: removed %s (%llu bytes)", e.path.c_str(),
                static_cast<unsigned long long>(e.bytes));
  }
  return removed;
}

AvatarStore::AvatarStore(AvatarStoreConfig config, DaemonStats& stats)
    : config_(std::move(config)), stats_(stats) {
  if (!enabled()) return;
  std::error_code ec;
  fs::create_directories(config_.dir, ec);  // a failure shows on the first write, which is retried
  stats_.temp_files_removed += remove_stale_temp_files(config_.dir);
  retry_thread_ = std::thread([this] { retry_loop(); });
}

AvatarStore::~AvatarStore() { stop(); }

size_t AvatarStore::pending() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pending_.size();
}

bool AvatarStore::write(const Pending& p, std::string& path, std::string& error) {
  try {
    std::error_code ec;
    fs::create_directories(config_.dir, ec);
    path = (fs::path(config_.dir) / (p.session + ".glb")).string();
    write_file_atomic(path, p.glb->data(), p.glb->size());
    ++stats_.avatars_written;
    stats_.avatars_pruned += prune(config_.dir, config_.max_files, config_.max_bytes, path);
    return true;
  } catch (const std::exception& e) {
    ++stats_.avatar_writes_failed;
    error = e.what();
    path.clear();
    return false;
  }
}

std::string AvatarStore::save(const std::string& session,
                              std::shared_ptr<const std::vector<uint8_t>> glb, Written written) {
  if (!enabled() || !glb) return "";
  Pending p{session, std::move(glb), std::move(written)};
  std::string path, error;
  if (write(p, path, error)) return path;
  HC_LOG_ERROR("session %s: cannot write its avatar (%s); retrying in the background",
               session.c_str(), error.c_str());
  std::lock_guard<std::mutex> lock(mutex_);
  if (stop_) return "";
  pending_.push_back(std::move(p));
  while (pending_.size() > config_.max_pending) {
    HC_LOG_ERROR("session %s: its avatar is dropped unwritten: %zu newer ones wait for the disk",
                 pending_.front().session.c_str(), config_.max_pending);
    pending_.pop_front();
  }
  stats_.avatar_writes_pending = pending_.size();
  wake_.notify_all();
  return "";
}

void AvatarStore::retry_loop() {
  auto delay = config_.retry_initial;
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    if (pending_.empty()) {
      wake_.wait(lock, [this] { return stop_ || !pending_.empty(); });
      delay = config_.retry_initial;
      continue;
    }
    if (wake_.wait_for(lock, delay, [this] { return stop_; })) break;
    Pending p = pending_.front();
    lock.unlock();
    std::string path, error;
    const bool ok = write(p, path, error);
    if (ok) {
      HC_LOG_INFO("session %s: wrote %s on a retry", p.session.c_str(), path.c_str());
      if (p.written) p.written(p.session, path);
    }
    lock.lock();
    if (ok) {
      if (!pending_.empty() && pending_.front().session == p.session) pending_.pop_front();
      delay = config_.retry_initial;
    } else {
      delay = std::min(config_.retry_max, delay * 2);
    }
    stats_.avatar_writes_pending = pending_.size();
  }
}

void AvatarStore::stop() {
  std::deque<Pending> left;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stop_) return;
    stop_ = true;
    left.swap(pending_);
  }
  wake_.notify_all();
  if (retry_thread_.joinable()) retry_thread_.join();
  for (const Pending& p : left) {
    std::string path, error;
    if (write(p, path, error)) {
      if (p.written) p.written(p.session, path);
    } else {
      HC_LOG_ERROR("session %s: its avatar was never written: %s", p.session.c_str(),
                   error.c_str());
    }
  }
  stats_.avatar_writes_pending = 0;
}

}  // namespace headcast::service
