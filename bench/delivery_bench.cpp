// Delivery of avatar versions to many subscribers over loopback gRPC: the daemon's
// service and hub as headcastd runs them (Pipeline constructed but not started, so the
// versions come from the benchmark at a fixed rate instead of from a camera).
//
// Latency = "version ready" (the hub gets it: MeshUpdate.ready_unix_us) to "received"
// (the subscriber's Read() returned it), per subscriber and version; bytes = the
// serialized AvatarUpdate of a mesh update. Client and server share the machine's cores,
// so this measures the worst case of a kiosk whose clients run beside it.
#include <benchmark/benchmark.h>
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <random>
#include <thread>

#include "capture/frame_source.h"
#include "core/database/head_database.h"
#include "core/model/face_model.h"
#include "core/fitting/landmark_fit.h"
#include "core/shape/shape_methods.h"
#include "core/shape/shape_reconstructor.h"
#include "service/headcast_service.h"
#include "service/unix_time.h"

namespace headcast::service {
namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

struct Rig {
  FaceModel model = FaceModel::load(std::string(HEADCAST_BENCH_DATA_DIR) + "/ict");
  HeadDatabase db = HeadDatabase::build(model, sample_database_heads(model, 4, 1));
  ShapeReconstructor regions{model, db};
  LandmarkFitter fitter{model};
  ShapeMethods shape{regions, fitter};
  AvatarTopology topology = AvatarTopology::build(model);
  DaemonStats stats;
  AvatarHub hub{stats};
  Pipeline pipeline{model, shape, topology, make_dlib_landmark_detector(),
                    capture::open_frame_source("file:" + std::string(HEADCAST_BENCH_DATA_DIR) + "/samples/head_turn.avi"),
                    hub, stats, PipelineConfig{}};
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

void BM_Delivery(benchmark::State& state) {
  const int subscribers = static_cast<int>(state.range(0));
  const int versions = 20;
  const auto interval = std::chrono::milliseconds(100);  // a new shape every 100 ms (a busy session)
  Rig rig;
  std::mutex mutex;
  std::vector<double> latencies;
  std::vector<size_t> mesh_bytes;
  size_t topology_bytes = 0;
  std::atomic<int> ready{0}, complete{0};
  std::vector<std::unique_ptr<grpc::ClientContext>> contexts(subscribers);
  std::vector<std::thread> threads;
  for (int i = 0; i < subscribers; ++i) {
    contexts[i] = std::make_unique<grpc::ClientContext>();
    threads.emplace_back([&, i] {
      grpc::ChannelArguments args;
      args.SetMaxReceiveMessageSize(16 << 20);
      args.SetInt("grpc.use_local_subchannel_pool", 1);  // one connection per client, as on real headsets
      auto stub = v1::Headcast::NewStub(
          grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(rig.port), grpc::InsecureChannelCredentials(), args));
      auto reader = stub->Subscribe(contexts[i].get(), v1::SubscribeRequest{});
      v1::AvatarUpdate u;
      std::vector<double> mine;
      bool counted = false;
      while (reader->Read(&u)) {
        if (u.has_topology() && !counted) {
          counted = true;
          ++ready;
          std::lock_guard<std::mutex> lock(mutex);
          topology_bytes = u.ByteSizeLong();
        }
        if (!u.has_mesh()) continue;
        mine.push_back((unix_us() - u.mesh().ready_unix_us()) / 1e3);
        {
          std::lock_guard<std::mutex> lock(mutex);
          mesh_bytes.push_back(u.ByteSizeLong());
        }
        if (u.mesh().version() == static_cast<uint64_t>(versions)) break;
      }
      ++complete;
      std::lock_guard<std::mutex> lock(mutex);
      latencies.insert(latencies.end(), mine.begin(), mine.end());
    });
  }

  std::mt19937 rng(7);
  std::normal_distribution<float> n(0, 1);
  for (auto _ : state) {
    SessionView view;
    view.id = "bench";
    view.state = SessionState::kLive;
    rig.hub.update(view.id, [&](SessionView& v) { v = view; }, true);
    while (ready < subscribers) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    for (int v = 1; v <= versions; ++v) {
      std::vector<float> c(40);
      for (float& x : c) x = n(rng);
      AvatarVersion av;
      av.mesh_version = static_cast<uint64_t>(v);
      av.vertices_cm = std::make_shared<const std::vector<float>>(rig.model.shape(c));
      const std::vector<float> positions = rig.topology.positions_m(*av.vertices_cm);
      // Stamped when the shape is ready, before the encodings, as the pipeline does.
      view.version = std::make_shared<const PublishedVersion>(av, positions, rig.topology.base_positions_m, unix_us());
      rig.hub.update(view.id, [&](SessionView& v) { v = view; }, true);
      std::this_thread::sleep_for(interval);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (complete < subscribers && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (auto& c : contexts) c->TryCancel();
  for (auto& t : threads) t.join();
  std::sort(mesh_bytes.begin(), mesh_bytes.end());
  state.counters["subscribers"] = subscribers;
  state.counters["p50_ms"] = percentile(latencies, 0.5);
  state.counters["p99_ms"] = percentile(latencies, 0.99);
  state.counters["max_ms"] = percentile(latencies, 1.0);
  state.counters["mesh_update_KB"] = mesh_bytes.empty() ? 0 : mesh_bytes[mesh_bytes.size() / 2] / 1024.0;
  state.counters["topology_KB"] = topology_bytes / 1024.0;
  state.counters["received"] = static_cast<double>(latencies.size());
  state.counters["skipped"] = static_cast<double>(subscribers * versions) - static_cast<double>(latencies.size());
}
BENCHMARK(BM_Delivery)->Arg(20)->Arg(100)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace headcast::service

BENCHMARK_MAIN();
