#include "service/daemon.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include <algorithm>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>

#include "core/common/error.h"
#include "core/database/database_cache.h"
#include "core/model/face_model.h"
#include "core/fitting/landmark_fit.h"
#include "core/landmarks/landmarker.h"
#include "core/shape/shape_methods.h"
#include "core/shape/shape_reconstructor.h"
#include "service/avatar_texturer.h"
#include "service/headcast_service.h"
#include "service/log.h"
#include "service/nats/nats_publisher.h"

namespace headcast::service {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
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
  std::unique_ptr<NatsPublisher> publisher;  // --publish only
  std::mutex shutdown_mutex;
  bool shut_down = false;

  Parts(const DaemonConfig& c, FaceModel m, std::optional<HeadDatabase> d, AvatarTextureFn texture)
      : model(std::move(m)),
        db(std::move(d)),
        regions(db ? std::optional<ShapeReconstructor>(std::in_place, model, *db) : std::nullopt),
        fitter(model),
        shape(regions ? ShapeMethods(*regions, fitter) : ShapeMethods(fitter)),
        topology(AvatarTopology::build(model)),
        hub(stats),
        pipeline(model, shape, topology, make_landmark_detector(parse_landmarker(c.landmarker), c.landmark_model),
                 capture::open_frame_source(c.source.empty() ? default_source() : c.source), hub, stats,
                 PipelineConfig{c.gone_timeout_s, c.out_dir, {}, {}, std::move(texture), parse_shape_method(c.method)}),
        service(model, topology, hub, pipeline, stats, c.token_file.empty() ? "" : read_token_file(c.token_file),
                ServiceLimits{c.max_push_frame_bytes, c.max_push_fps, 1 << 20}) {}
};

Daemon::Daemon(const DaemonConfig& config, AvatarTextureFn texture) {
  config.check();
  FaceModel model = FaceModel::load_default();
  std::optional<HeadDatabase> db;
  if (shape_method_needs_database(parse_shape_method(config.method)))
    db = load_or_build_database(model, config.db.empty() ? default_database_path() : config.db, /*verbose=*/true);
  // The texturer keeps a reference to the model: it lives in Parts, beside it.
  const bool builtin_texture = !texture && config.texture_size > 0;
  auto texturer = std::make_shared<std::unique_ptr<AvatarTexturer>>();
  if (builtin_texture)
    texture = [texturer](const std::vector<float>& v, const AvatarSlots& s) { return (**texturer)(v, s); };
  parts_ = std::make_unique<Parts>(config, std::move(model), std::move(db), std::move(texture));
  if (builtin_texture) {
    TextureParams tp;
    tp.size = config.texture_size;
    *texturer = std::make_unique<AvatarTexturer>(parts_->model, tp);
  }

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  std::shared_ptr<grpc::ServerCredentials> creds = grpc::InsecureServerCredentials();
  if (!config.tls_cert.empty()) {
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back({read_text(config.tls_key), read_text(config.tls_cert)});
    creds = grpc::SslServerCredentials(ssl);
  }
  grpc::ServerBuilder builder;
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
  if (config.publish.enabled())
    parts_->publisher = std::make_unique<NatsPublisher>(
        config.publish, parts_->hub, parts_->model, parts_->topology,
        config.token_file.empty() ? "" : read_token_file(config.token_file), parts_->stats);
  parts_->pipeline.start();
  HC_LOG_INFO("listening on %s (port %d)%s%s; source %s", config.listen.c_str(), port_,
              config.tls_cert.empty() ? "" : ", TLS", config.token_file.empty() ? "" : ", token required",
              parts_->pipeline.source_description().c_str());
}

Daemon::~Daemon() { shutdown(); }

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
  if (parts_->publisher) parts_->publisher->stop();  // ... and published
  parts_->hub.shutdown();
  server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  HC_LOG_INFO("stopped");
}

}  // namespace headcast::service
