#pragma once
// headcastd in one object: loads the model, database and landmark detector, opens the
// source, starts the pipeline and the gRPC server (with the health service and
// reflection). main() runs one; the end-to-end tests run one in-process on port 0.
#include <memory>
#include <string>

#include "core/avatar/incremental_avatar.h"
#include "service/daemon_config.h"

namespace grpc {
class Server;
}

namespace headcast::service {

class MetricsServer;

class Daemon {
 public:
  // Throws headcast::Error on a bad setting, a missing file or a port it cannot bind.
  // texture: makes each version's textures (see PipelineConfig::texture); empty: the
  // texture pipeline at config.texture_size (none if 0).
  explicit Daemon(const DaemonConfig& config, AvatarTextureFn texture = {});
  ~Daemon();

  int port() const { return port_; }  // the bound port (useful with listen "host:0")
  int metrics_port() const;           // the --metrics port (0: none)
  // Blocks until shutdown() is called from another thread (or a signal handler's helper).
  void wait();
  // Stops taking frames, finishes and writes the live session, then stops the server
  // (streams end with UNAVAILABLE). Idempotent.
  void shutdown();

 private:
  struct Parts;
  std::unique_ptr<Parts> parts_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<MetricsServer> metrics_;
  int port_ = 0;
};

}  // namespace headcast::service
