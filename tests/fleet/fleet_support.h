#pragma once
// Fixtures for the fleet tests: a nats-server of the test's own (free port, own store
// dir, stopped at the end), child processes (`headcast relay`, `headcast watch`), and a
// subscriber through a relay that records what it got.
#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "headcast/v1/headcast.grpc.pb.h"
#include "service/daemon_config.h"

namespace headcast::fleet_test {

int free_port();
bool nats_server_installed();

// A child process with stdout and stderr into files; killed (SIGKILL) when destroyed.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& log_prefix);
  ~Child();
  void kill_now();                         // SIGKILL, as a crash would
  int stop();                              // SIGTERM, wait; the exit status
  int wait(std::chrono::seconds timeout);  // -1 on timeout (the child is then killed)
  bool running();
  std::string out() const;  // stdout so far
  std::string err() const;
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  std::string out_path_, err_path_;
  int status_ = -1;
};

// nats-server -js on 127.0.0.1, with the max_payload docs/DEPLOYMENT.md asks for.
class NatsServer {
 public:
  // user/password: require them (else no authentication).
  explicit NatsServer(const std::string& user = "", const std::string& password = "");
  ~NatsServer();
  std::string url() const { return "nats://127.0.0.1:" + std::to_string(port_); }
  int port() const { return port_; }
  void kill_now();  // SIGKILL
  void start();     // again, same port and store
  bool wait_ready(std::chrono::seconds timeout);

 private:
  int port_;
  std::string dir_, user_, password_;
  std::unique_ptr<Child> child_;
};

std::string headcast_binary();

// A kiosk config: the e2e test clip as the camera, publishing to `nats` as `kiosk`.
service::DaemonConfig kiosk_config(const std::string& nats_url, const std::string& kiosk);
// The same kiosk without a camera of its own (a wall it sees no face in): a phone pushes
// every face it gets.
service::DaemonConfig pushed_kiosk_config(const std::string& nats_url, const std::string& kiosk);

std::unique_ptr<v1::Headcast::Stub> stub_at(const std::string& address);

// Subscribe through a relay (or a daemon), in a thread; keeps the newest of everything.
class FleetSubscriber {
 public:
  struct Session {
    bool topology = false, live_seen = false, finished = false;
    uint64_t mesh_version = 0, status_mesh_version = 0, status_texture_version = 0;
    std::map<std::string, uint64_t> texture_versions;  // complete textures, by material
    std::vector<uint64_t> mesh_versions;               // every mesh received, in order
  };
  FleetSubscriber(const std::string& address, const std::string& kiosk,
                  const std::string& token = "", const std::string& session = "");
  ~FleetSubscriber();
  std::map<std::string, Session> sessions() const;
  // expression_basis targets of every Topology this stream received, in order.
  std::vector<int> topology_rig_targets() const;
  std::vector<double> latencies_ms() const;  // ready -> received, meshes made after subscribing
  void cancel();
  grpc::Status finish();
  bool done() const { return done_; }

 private:
  void run();
  std::unique_ptr<v1::Headcast::Stub> stub_;
  grpc::ClientContext ctx_;
  v1::SubscribeRequest req_;
  mutable std::mutex mutex_;
  std::map<std::string, Session> sessions_;
  std::vector<double> latencies_;
  std::vector<int> topology_rig_targets_;
  int64_t subscribed_us_;
  grpc::Status status_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

// Polls `pred` every 50 ms until it holds or the deadline passes.
template <typename F>
bool wait_until(F pred, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return pred();
}

}  // namespace headcast::fleet_test
