#pragma once
// --metrics ADDR: a minimal plain-HTTP endpoint for Prometheus. GET /metrics answers the
// text made by `render` (stats_report.h); anything else gets 404. One request at a time
// on its own thread, each bounded by a read timeout, so a stuck scraper never holds it.
// Meant for loopback or a trusted network: it has no TLS and no token.
#include <atomic>
#include <functional>
#include <string>
#include <thread>

namespace headcast::service {

class MetricsServer {
 public:
  // Binds host:port (IPv4, "localhost" allowed; port 0 picks one). Throws headcast::Error.
  MetricsServer(const std::string& address, std::function<std::string()> render);
  ~MetricsServer();
  int port() const { return port_; }
  void stop();

 private:
  void run();
  void serve(int fd);
  std::function<std::string()> render_;
  int listen_fd_ = -1, port_ = 0;
  int wake_[2] = {-1, -1};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace headcast::service
