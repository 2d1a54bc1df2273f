#pragma once
// headcastd in one object: loads the model, database and landmark detector, opens the
// source, starts the pipeline and the gRPC server (with the health service and
// reflection). main() runs one; the end-to-end tests run one in-process on port 0.
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "core/avatar/incremental_avatar.h"
#include "service/daemon_config.h"

namespace grpc {
class Server;
}

namespace headcast::service {

class MetricsServer;
namespace http {
class WebServer;
}

class Daemon {
 public:
  // Throws headcast::Error on a bad setting, a missing file or a port it cannot bind.
  // texture: makes each version's textures (ReconstructionConfig::texture); empty: the
  // avatar builder's at config.texture_size (none if 0), as `headcast reconstruct` makes them.
  explicit Daemon(const DaemonConfig& config, AvatarTextureFn texture = {});
  ~Daemon();

  int port() const { return port_; }  // the bound port (useful with listen "host:0")
  int metrics_port() const;           // the --metrics port (0: none)
  int http_port() const;              // the --http port (0: none)
  // Blocks until shutdown() is called from another thread (or a signal handler's helper).
  void wait();
  // Stops taking frames, finishes and writes the live session, then stops the server
  // (streams end with UNAVAILABLE). Idempotent.
  void shutdown();
  // True when the daemon shut itself down because the camera delivered no frame for
  // config.give_up_after_s (headcastd then exits 1).
  bool gave_up() const { return gave_up_; }

 private:
  void watch_for_frames(double give_up_after_s);

  struct Parts;
  std::unique_ptr<Parts> parts_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<MetricsServer> metrics_;
  std::unique_ptr<http::WebServer> http_;
  int port_ = 0;
  std::mutex watchdog_mutex_;
  std::condition_variable watchdog_cv_;
  bool watchdog_stop_ = false;
  std::atomic<bool> gave_up_{false};
  std::thread watchdog_;  // only with give_up_after_s > 0
};

}  // namespace headcast::service
