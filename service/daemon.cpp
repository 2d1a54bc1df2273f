#include "service/daemon.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/impl/server_builder_option.h>
#include <grpcpp/impl/server_builder_plugin.h>

#include <algorithm>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>

#include "core/common/error.h"
#include "core/database/database_cache.h"
#include "core/fitting/landmark_fit.h"
#include "core/model/face_model.h"
#include "core/shape/shape_methods.h"
#include "core/shape/shape_reconstructor.h"
#include "service/avatar_texturer.h"
#include "service/headcast_service.h"
#include "service/log.h"
#include "service/metrics_server.h"
#include "service/stats_report.h"

namespace headcast::service {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// capture/ reports refused frames and library messages through this: one log format.
void capture_to_log(capture::CaptureLogLevel level, const std::string& line) {
  if (level == capture::CaptureLogLevel::kWarn)
    HC_LOG_WARN("capture: %s", line.c_str());
  else
    HC_LOG_INFO("capture: %s", line.c_str());
}

// Linking gRPC's reflection library registers its plugin for every server (a static
// initializer), so "off" has to take it out of the builder's plugin list again.
class WithoutReflection : public grpc::ServerBuilderOption {
 public:
  void UpdateArguments(grpc::ChannelArguments*) override {}
  void UpdatePlugins(std::vector<std::unique_ptr<grpc::ServerBuilderPlugin>>* plugins) override {
    plugins->erase(
        std::remove_if(plugins->begin(), plugins->end(),
                       [](const auto& p) { return p->name() == "proto_server_reflection"; }),
        plugins->end());
  }
};

capture::DecodeLimits decode_limits(const DaemonConfig& c) {
  capture::DecodeLimits l;
  l.max_pixels = c.max_frame_pixels;
  return l;
}

PipelineConfig pipeline_config(const DaemonConfig& c, AvatarTextureFn texture,
                               std::function<void(bool)> camera, const LandmarkFitter* fitter) {
  PipelineConfig p;
  p.gone_timeout_s = c.gone_timeout_s;
  p.out_dir = c.out_dir;
  p.texture = std::move(texture);
  p.method = parse_shape_method(c.method);
  p.out_max_files = c.out_max_files;
  p.out_max_bytes = c.out_max_bytes;
  p.on_camera_state = std::move(camera);
  p.identity_fitter = fitter;
  return p;
}

ServiceLimits service_limits(const DaemonConfig& c) {
  ServiceLimits l;
  l.max_push_frame_bytes = c.max_push_frame_bytes;
  l.max_push_fps = c.max_push_fps;
  l.chunk_bytes = 1 << 20;
  l.push_decode = decode_limits(c);
  l.max_subscribers_per_peer = c.max_subscribers_per_peer;
  l.max_get_avatar_per_peer = c.max_get_avatar_per_peer;
  l.max_push_streams_per_peer = c.max_push_streams_per_peer;
  return l;
}

}  // namespace

struct Daemon::Parts {
  FaceModel model;
  std::optional<HeadDatabase> db;            // only for the methods that use it
  std::optional<ShapeReconstructor> regions;
  LandmarkFitter fitter;
  ShapeMethods shape;
  AvatarTopology topology;
  DaemonStats stats;
  AvatarHub hub;
  Pipeline pipeline;
  HeadcastService service;
  std::mutex shutdown_mutex;
  bool shut_down = false;

  Parts(const DaemonConfig& c, FaceModel m, std::optional<HeadDatabase> d, AvatarTextureFn texture,
        std::function<void(bool)> camera_state)
      : model(std::move(m)),
        db(std::move(d)),
        regions(db ? std::optional<ShapeReconstructor>(std::in_place, model, *db) : std::nullopt),
        fitter(model),
        shape(regions ? ShapeMethods(*regions, fitter) : ShapeMethods(fitter)),
        topology(AvatarTopology::build(model)),
        hub(stats),
        pipeline(model, shape, topology, make_dlib_landmark_detector(c.landmark_model),
                 capture::open_frame_source(c.source.empty() ? default_source() : c.source,
                                            decode_limits(c)),
                 hub, stats,
                 pipeline_config(c, std::move(texture), std::move(camera_state), &fitter)),
        service(model, topology, hub, pipeline, stats,
                c.token_file.empty() ? "" : read_token_file(c.token_file), service_limits(c)) {}
};

Daemon::Daemon(const DaemonConfig& config, AvatarTextureFn texture) {
  config.check();
  capture::set_capture_log_sink(&capture_to_log);
  FaceModel model = FaceModel::load_default();
  std::optional<HeadDatabase> db;
  if (shape_method_needs_database(parse_shape_method(config.method)))
    db = load_or_build_database(model, config.db.empty() ? default_database_path() : config.db, /*verbose=*/true);
  // The texturer keeps a reference to the model: it lives in Parts, beside it.
  const bool builtin_texture = !texture && config.texture_size > 0;
  auto texturer = std::make_shared<std::unique_ptr<AvatarTexturer>>();
  if (builtin_texture)
    texture = [texturer](const std::vector<float>& v, const AvatarSlots& s) { return (**texturer)(v, s); };
  // Health follows the camera: NOT_SERVING while no frame arrives, SERVING once back.
  // Called on the capture thread, which starts after server_ exists.
  auto camera_state = [this](bool ok) {
    if (!server_) return;
    server_->GetHealthCheckService()->SetServingStatus("", ok);
    server_->GetHealthCheckService()->SetServingStatus("headcast.v1.Headcast", ok);
  };
  parts_ = std::make_unique<Parts>(config, std::move(model), std::move(db), std::move(texture),
                                   camera_state);
  if (builtin_texture) {
    TextureParams tp;
    tp.size = config.texture_size;
    *texturer = std::make_unique<AvatarTexturer>(parts_->model, tp);
  }

  grpc::EnableDefaultHealthCheckService(true);
  // Reflection lists the whole API to anyone who asks (it answers without a token), so it
  // is opt-in. Health stays on without a token: load balancers probe it.
  if (config.reflection) grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  std::shared_ptr<grpc::ServerCredentials> creds = grpc::InsecureServerCredentials();
  if (!config.tls_cert.empty()) {
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back({read_text(config.tls_key), read_text(config.tls_cert)});
    creds = grpc::SslServerCredentials(ssl);
  }
  grpc::ServerBuilder builder;
  if (!config.reflection) builder.SetOption(std::make_unique<WithoutReflection>());
  builder.AddListeningPort(config.listen, creds, &port_);
  builder.RegisterService(&parts_->service);
  // Frames up to 4x the push limit (at least 16 MiB) still arrive whole, so the handler
  // can answer them RESOURCE_EXHAUSTED in band and the stream goes on; only beyond that
  // does gRPC itself end the stream (also RESOURCE_EXHAUSTED).
  builder.SetMaxReceiveMessageSize(
      static_cast<int>(std::clamp<size_t>(4 * config.max_push_frame_bytes, size_t{16} << 20, size_t{1} << 30)));
  server_ = builder.BuildAndStart();
  if (!server_ || port_ == 0) throw Error("cannot listen on '" + config.listen + "'");
  server_->GetHealthCheckService()->SetServingStatus("headcast.v1.Headcast", true);
  if (!config.metrics.empty()) {
    Parts* parts = parts_.get();
    metrics_ = std::make_unique<MetricsServer>(config.metrics, [parts] {
      v1::Stats s;
      fill_stats(parts->stats, parts->pipeline.source_description(), &s);
      return prometheus_text(s);
    });
  }
  parts_->pipeline.start();
  HC_LOG_INFO("listening on %s (port %d)%s%s; source %s", config.listen.c_str(), port_,
              config.tls_cert.empty() ? "" : ", TLS", config.token_file.empty() ? "" : ", token required",
              parts_->pipeline.source_description().c_str());
}

Daemon::~Daemon() { shutdown(); }

int Daemon::metrics_port() const { return metrics_ ? metrics_->port() : 0; }

void Daemon::wait() { server_->Wait(); }

void Daemon::shutdown() {
  {
    std::lock_guard<std::mutex> lock(parts_->shutdown_mutex);
    if (parts_->shut_down) return;
    parts_->shut_down = true;
  }
  HC_LOG_INFO("shutting down: finishing the live session");
  server_->GetHealthCheckService()->Shutdown();
  parts_->pipeline.stop();  // the live session's avatar is written before streams close
  parts_->hub.shutdown();
  if (metrics_) metrics_->stop();
  server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  HC_LOG_INFO("stopped");
}

}  // namespace headcast::service
