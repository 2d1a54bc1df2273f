// The fleet's delivery path, ready -> received, for 200 subscribers: through a relay
// (kiosk hub -> NatsPublisher -> nats-server -> `headcast relay` -> gRPC) next to the
// direct path (kiosk hub -> gRPC) measured in the same run, as in bench/delivery_bench.
// The versions come from the benchmark at a fixed rate (a busy session: a new shape every
// 100 ms). The relay and nats-server run as their own processes, so their CPU time
// (from /proc) gives the capacity figures of docs/DEPLOYMENT.md: CPU per delivered update.
// Needs nats-server (scripts/setup.sh); without it the relay benchmark says so and skips.
#include <arpa/inet.h>
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <grpcpp/grpcpp.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include "capture/frame_source.h"
#include "core/fitting/landmark_fit.h"
#include "core/model/face_model.h"
#include "core/shape/shape_methods.h"
#include "service/headcast_service.h"
#include "service/nats/nats_publisher.h"
#include "service/unix_time.h"

extern char** environ;

namespace headcast::service {
namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1,
                    static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

int free_port() {  // let the kernel pick one, then give it back
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

struct Child {
  pid_t pid = -1;
  explicit Child(std::vector<std::string> argv) {
    std::vector<char*> a;
    for (auto& s : argv) a.push_back(s.data());
    a.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    if (posix_spawnp(&pid, a[0], &fa, nullptr, a.data(), environ) != 0) pid = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Child() {
    if (pid > 0) kill(pid, SIGKILL), waitpid(pid, nullptr, 0);
  }
  double cpu_s() const {  // user + system time so far, from /proc/<pid>/stat
    std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::stringstream ss(text.substr(text.rfind(')') + 2));
    std::string f;
    std::vector<std::string> fields;
    while (ss >> f) fields.push_back(f);
    if (fields.size() < 13) return 0;
    return (std::stod(fields[11]) + std::stod(fields[12])) /
           static_cast<double>(sysconf(_SC_CLK_TCK));
  }
};

bool nats_server_installed() {
  return access("/usr/sbin/nats-server", X_OK) == 0 || access("/usr/bin/nats-server", X_OK) == 0;
}

struct Rig {
  FaceModel model = FaceModel::load(std::string(HEADCAST_BENCH_DATA_DIR) + "/ict");
  LandmarkFitter fitter{model};
  ShapeMethods shape{fitter};
  AvatarTopology topology = AvatarTopology::build(model);
  DaemonStats stats;
  AvatarHub hub{stats};
  Pipeline pipeline{model,
                    shape,
                    topology,
                    make_dlib_landmark_detector(),
                    capture::open_frame_source("file:" + std::string(HEADCAST_BENCH_DATA_DIR) +
                                               "/samples/head_turn.avi"),
                    hub,
                    stats,
                    PipelineConfig{}};
  HeadcastService service{model, topology, hub, pipeline, stats, "", ServiceLimits{}};
  std::unique_ptr<grpc::Server> server;
  int port = 0;
  Rig() {
    grpc::ServerBuilder b;
    b.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    b.RegisterService(&service);
    server = b.BuildAndStart();
  }
  ~Rig() {
    hub.shutdown();
    server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(1));
  }
};

struct Result {
  std::vector<double> latencies;
  size_t mesh_bytes = 0;
  double seconds = 0;
};

// `subscribers` streams to `address` (asking for `kiosk`), then `versions` shapes at 100 ms.
Result deliver(
    Rig& rig, const std::string& address, const std::string& kiosk, int subscribers, int versions,
    const std::function<bool()>& ready_to_publish = [] { return true; }) {
  std::mutex mutex;
  Result r;
  std::atomic<int> ready{0}, complete{0};
  std::vector<std::unique_ptr<grpc::ClientContext>> contexts(subscribers);
  std::vector<std::thread> threads;
  // A session first, so that every subscriber has its topology before the versions start.
  SessionView view;
  view.id = "bench-" + std::to_string(unix_us());
  view.state = SessionState::kLive;
  view.started_unix_ms = unix_us() / 1000;
  rig.hub.update(view.id, [&](SessionView& v) { v = view; }, true);
  while (!ready_to_publish()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  for (int i = 0; i < subscribers; ++i) {
    contexts[i] = std::make_unique<grpc::ClientContext>();
    threads.emplace_back([&, i] {
      grpc::ChannelArguments args;
      args.SetMaxReceiveMessageSize(16 << 20);
      args.SetInt("grpc.use_local_subchannel_pool",
                  1);  // one connection per client, as on real headsets
      auto stub = v1::Headcast::NewStub(
          grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args));
      v1::SubscribeRequest req;
      req.set_kiosk(kiosk);
      auto reader = stub->Subscribe(contexts[i].get(), req);
      v1::AvatarUpdate u;
      std::vector<double> mine;
      bool counted = false;
      while (reader->Read(&u)) {
        if (u.has_topology() && !counted) counted = true, ++ready;
        if (!u.has_mesh()) continue;
        mine.push_back((unix_us() - u.mesh().ready_unix_us()) / 1e3);
        if (i == 0) r.mesh_bytes = u.ByteSizeLong();
        if (u.mesh().version() == static_cast<uint64_t>(versions)) break;
      }
      ++complete;
      std::lock_guard<std::mutex> lock(mutex);
      r.latencies.insert(r.latencies.end(), mine.begin(), mine.end());
    });
  }
  const auto wait_end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (ready < subscribers && std::chrono::steady_clock::now() < wait_end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::mt19937 rng(7);
  std::normal_distribution<float> n(0, 1);
  const auto t0 = std::chrono::steady_clock::now();
  for (int v = 1; v <= versions; ++v) {
    std::vector<float> c(40);
    for (float& x : c) x = n(rng);
    AvatarVersion av;
    av.mesh_version = static_cast<uint64_t>(v);
    av.vertices_cm = std::make_shared<const std::vector<float>>(rig.model.shape(c));
    const std::vector<float> positions = rig.topology.positions_m(*av.vertices_cm);
    view.version = std::make_shared<const PublishedVersion>(
        av, positions, rig.topology.base_positions_m, unix_us());
    rig.hub.update(view.id, [&](SessionView& v) { v = view; }, true);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (complete < subscribers && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (auto& c : contexts) c->TryCancel();
  for (auto& t : threads) t.join();
  return r;
}

void report(benchmark::State& state, const Result& r, int subscribers, int versions) {
  state.counters["subscribers"] = subscribers;
  state.counters["p50_ms"] = percentile(r.latencies, 0.5);
  state.counters["p99_ms"] = percentile(r.latencies, 0.99);
  state.counters["max_ms"] = percentile(r.latencies, 1.0);
  state.counters["mesh_update_KB"] = r.mesh_bytes / 1024.0;
  state.counters["received"] = static_cast<double>(r.latencies.size());
  state.counters["skipped"] =
      static_cast<double>(subscribers * versions) - static_cast<double>(r.latencies.size());
}

constexpr int kVersions = 20;

void BM_DirectDelivery(benchmark::State& state) {
  const int subscribers = static_cast<int>(state.range(0));
  Rig rig;
  Result r;
  for (auto _ : state)
    r = deliver(rig, "127.0.0.1:" + std::to_string(rig.port), "", subscribers, kVersions);
  report(state, r, subscribers, kVersions);
}

void BM_RelayDelivery(benchmark::State& state) {
  if (!nats_server_installed()) {
    state.SkipWithError("nats-server is not installed (scripts/setup.sh)");
    return;
  }
  const int subscribers = static_cast<int>(state.range(0));
  const int nats_port = free_port(), relay_port = free_port();
  const std::string dir =
      std::filesystem::temp_directory_path() / ("headcast_relay_bench_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/nats.conf") << "max_payload: 8MB\n";
  Child nats({"nats-server", "-js", "-a", "127.0.0.1", "-p", std::to_string(nats_port), "-sd",
              dir + "/store", "-c", dir + "/nats.conf"});
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const std::string url = "nats://127.0.0.1:" + std::to_string(nats_port);
  Rig rig;
  PublishConfig pc;
  pc.nats.url = url;
  pc.kiosk = "bench";
  pc.glb_bucket = "";
  NatsPublisher publisher(pc, rig.hub, rig.model, rig.topology, "", rig.stats);
  Child relay({std::string(HEADCAST_BENCH_BINARY_DIR) + "/client/headcast", "relay", "--nats", url,
               "--listen", "127.0.0.1:" + std::to_string(relay_port)});
  const std::string address = "127.0.0.1:" + std::to_string(relay_port);
  // Until the relay knows the kiosk (its stream exists and the relay serves).
  const auto known = [&] {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(1));
    v1::ListSessionsRequest req;
    req.set_kiosk("bench");
    v1::ListSessionsResponse resp;
    return v1::Headcast::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()))
        ->ListSessions(&ctx, req, &resp)
        .ok();
  };
  Result r;
  double relay_cpu = 0, nats_cpu = 0;
  const uint64_t bytes0 = publisher.counters().bytes, msgs0 = publisher.counters().messages;
  for (auto _ : state) {
    const double relay0 = relay.cpu_s(), nats0 = nats.cpu_s();
    r = deliver(rig, address, "bench", subscribers, kVersions, known);
    relay_cpu = relay.cpu_s() - relay0;
    nats_cpu = nats.cpu_s() - nats0;
  }
  report(state, r, subscribers, kVersions);
  const double delivered = static_cast<double>(r.latencies.size());
  state.counters["relay_cpu_s"] = relay_cpu;
  state.counters["nats_cpu_s"] = nats_cpu;
  // CPU per delivered mesh update (relay), and what one core sustains at 10 meshes/s each.
  state.counters["relay_cpu_us_per_update"] = delivered > 0 ? relay_cpu * 1e6 / delivered : 0;
  state.counters["subscribers_per_relay_core_at_10Hz"] =
      relay_cpu > 0 ? delivered / relay_cpu / 10.0 : 0;
  state.counters["published_msgs"] = static_cast<double>(publisher.counters().messages - msgs0);
  state.counters["published_KB"] =
      static_cast<double>(publisher.counters().bytes - bytes0) / 1024.0;
  publisher.stop();
  std::filesystem::remove_all(dir);
}

BENCHMARK(BM_DirectDelivery)
    ->Arg(100)
    ->Arg(200)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_RelayDelivery)
    ->Arg(100)
    ->Arg(200)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace headcast::service

BENCHMARK_MAIN();
