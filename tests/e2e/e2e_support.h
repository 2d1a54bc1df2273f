#pragma once
// Fixtures for the end-to-end tests: a small head database, a rendered head-turn clip
// used as the daemon's virtual camera, an in-process headcastd on an ephemeral port, and
// a subscriber that records what it received and when.
#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "headcast/v1/headcast.grpc.pb.h"
#include "service/daemon.h"

namespace headcast::e2e {

// A scratch folder for this test process (removed at exit).
const std::string& scratch_dir();

// A 20-head database cache, built once per process (~1 s; the default 217 heads take ~5 s).
const std::string& small_db_path();

// A looping person: 2 frames frontal far away (80 cm), 2 frontal closer (55 cm) (a better frontal: a
// second mesh version), 3 turned to yaw -30, 3 to +30, then 8 frames without anyone
// (0.8 s at 10 fps: longer than the tests' gone timeout, so each loop is one session).
// MJPEG AVI, 640x480, 10 fps. Rendered once per process.
const std::string& head_turn_clip();

constexpr double kTestGoneTimeoutS = 0.4;

// The config the tests start from: the clip as a looping real-time camera, port 0.
service::DaemonConfig test_config();

// grpc helpers
std::unique_ptr<v1::Headcast::Stub> stub(int port);
std::string address(int port);

int64_t unix_us();

// Subscribes in a thread and records every update. Optionally sleeps after each message
// (a deliberately slow client).
class RecordingSubscriber {
 public:
  struct Event {
    v1::AvatarUpdate::KindCase kind;
    std::string session;
    uint64_t version = 0;        // mesh version (kMesh) or mesh_version (kStatus)
    int state = 0;               // kStatus
    double latency_ms = 0;       // kMesh: ready -> received
    size_t bytes = 0;
  };

  RecordingSubscriber(int port, std::chrono::milliseconds delay_per_message = std::chrono::milliseconds(0),
                      const std::string& token = "");
  ~RecordingSubscriber();

  // Waits until some session that this subscriber saw from its very beginning (topology
  // before any mesh) finished; returns its id, or "" on timeout.
  std::string wait_for_complete_session(std::chrono::seconds timeout);
  // Waits until this subscriber received the FINISHED status of `session`.
  bool wait_for_finished(const std::string& session, std::chrono::seconds timeout);
  std::vector<Event> events() const;
  std::vector<Event> events_of(const std::string& session) const;
  void cancel();
  grpc::Status finish();  // after cancel() or when the stream ended

 private:
  void run();
  std::unique_ptr<v1::Headcast::Stub> stub_;
  grpc::ClientContext ctx_;
  std::chrono::milliseconds delay_;
  mutable std::mutex mutex_;
  std::vector<Event> events_;
  grpc::Status status_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace headcast::e2e

namespace headcast::e2e {
// Runs tools/gltf_validator on a GLB; returns the number of errors (-1: no report),
// with the validator's messages in `log`.
int gltf_validator_errors(const std::string& glb_path, std::string& log);
// Runs a shell command, returns its exit status and stdout.
int run_command(const std::string& command, std::string& out);
}  // namespace headcast::e2e

namespace headcast::e2e {
// grpc.health.v1.Health/Check through a generic stub (Debian ships no generated health
// client): the HealthCheckResponse status (1 SERVING, 2 NOT_SERVING), -1 on failure.
int health_status(int port, const std::string& service);
}  // namespace headcast::e2e
