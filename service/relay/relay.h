#pragma once
// `headcast relay` in one object: a NATS connection, the gRPC server with the relay's
// headcast.v1 service, the health service (SERVING only while NATS is connected) and
// reflection. Stateless: everything it serves comes from NATS, so any number of relays can
// stand behind one gRPC load balancer and a client can move between them freely.
#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "service/nats/nats_connection.h"

namespace grpc {
class Server;
}

namespace headcast::relay {

class RelayService;

struct RelayConfig {
  fleet::NatsOptions nats;
  std::string listen = "127.0.0.1:50061";
  std::string tls_cert, tls_key;            // gRPC TLS (both or neither)
  std::string glb_bucket = "headcast-glb";  // where the kiosks store finished GLBs
};

class Relay {
 public:
  // Throws headcast::Error on bad settings, NATS credentials the server refuses, or a
  // port it cannot bind. An unreachable NATS is not an error: the relay starts NOT_SERVING.
  explicit Relay(const RelayConfig& c);
  ~Relay();
  int port() const { return port_; }
  bool nats_connected() const;
  void wait();
  void shutdown();  // streams end with UNAVAILABLE; idempotent

 private:
  void watch_nats();

  std::unique_ptr<fleet::NatsConnection> nats_;
  std::unique_ptr<RelayService> service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  std::atomic<bool> reconnected_{false}, stopping_{false};
  std::thread watcher_;
};

}  // namespace headcast::relay
