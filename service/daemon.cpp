#include "service/daemon.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/impl/server_builder_option.h>
#include <grpcpp/impl/server_builder_plugin.h>

#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>

#include "core/avatar/avatar_builder.h"
#include "core/common/binary_io.h"
#include "core/common/error.h"
#include "core/database/database_cache.h"
#include "core/fitting/landmark_fit.h"
#include "core/landmarks/landmarker.h"
#include "core/model/face_model.h"
#include "core/shape/shape_methods.h"
#include "core/shape/shape_reconstructor.h"
#include "service/headcast_service.h"
#include "service/http/web_server.h"
#include "service/listen_address.h"
#include "service/log.h"
#include "service/metrics_server.h"
#include "service/nats/nats_publisher.h"
#include "service/stats_report.h"

namespace headcast::service {
namespace {

// gRPC says only that it could not bind; binding a socket the same way says why
// ("Address already in use", "Cannot assign requested address", ...).
std::string why_cannot_listen(const std::string& listen) {
  std::string unresolved;
  addrinfo* found = resolve_listen_address(listen, unresolved);
  if (found == nullptr) return unresolved;
  std::string why = "gRPC refused it";
  for (addrinfo* a = found; a != nullptr; a = a->ai_next) {
    const int fd = socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    const int one = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);  // as gRPC does
    if (bind(fd, a->ai_addr, a->ai_addrlen) != 0) why = std::strerror(errno);
    close(fd);
  }
  freeaddrinfo(found);
  if (why == std::strerror(EADDRINUSE)) why = "address in use (is another headcastd running?)";
  return why;
}

// An out dir that cannot take a file would lose every avatar at its session's end: say so
// at start instead.
void check_out_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error("--out-dir '" + dir + "': cannot create it: " + ec.message());
  if (!fs::is_directory(dir)) throw Error("--out-dir '" + dir + "' is not a folder");
  const fs::path probe = fs::path(dir) / (".headcastd-write-test-" + std::to_string(getpid()));
  std::ofstream(probe) << "x";
  const bool written = fs::file_size(probe, ec) == 1 && !ec;
  fs::remove(probe, ec);
  if (!written) throw Error("--out-dir '" + dir + "' is not writable");
}

// The head database the method needs: an explicitly named file must exist (a typo would
// otherwise silently build 79 MB at the wrong place) unless building was asked for; the
// default cache is built on first use, as documented.
std::optional<HeadDatabase> database_for(const DaemonConfig& c, const FaceModel& model) {
  if (!shape_method_needs_database(parse_shape_method(c.method))) {
    if (!c.db.empty())
      HC_LOG_WARN("--db '%s' is not used: method %s needs no database", c.db.c_str(),
                  c.method.c_str());
    return std::nullopt;
  }
  check_database_path(c.db, c.build_db);
  return load_or_build_database(model, c.db.empty() ? default_database_path() : c.db,
                                /*verbose=*/true);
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
  p.sessions.gone_timeout_s = c.gone_timeout_s;
  p.sessions.identity_fitter = fitter;
  p.reconstruction.texture = std::move(texture);
  p.reconstruction.method = parse_shape_method(c.method);
  p.reconstruction.nice = c.reconstruction_nice;
  p.tracking.focal_px = c.focal_px;
  p.tracking.search_stride = c.search_stride;
  p.store.dir = c.out_dir;
  p.store.max_files = c.out_max_files;
  p.store.max_bytes = c.out_max_bytes;
  p.on_camera_state = std::move(camera);
  return p;
}

// The avatar builder that `headcast reconstruct` uses too: the --method shape, and the
// daemon's own textures at --texture-size (0: none; an embedder's texture function
// replaces them).
AvatarBuilderParams builder_params(const DaemonConfig& c, bool texture_given) {
  AvatarBuilderParams p;
  p.method = parse_shape_method(c.method);
  if (texture_given || c.texture_size <= 0) {
    p.texture.reset();
  } else {
    p.texture->size = c.texture_size;
  }
  return p;
}

ServiceLimits service_limits(const DaemonConfig& c) {
  ServiceLimits l;
  l.max_push_frame_bytes = c.max_push_frame_bytes;
  l.max_push_fps = c.max_push_fps;
  l.push_decode = decode_limits(c);
  l.max_subscribers_per_peer = c.max_subscribers_per_peer;
  l.max_get_avatar_per_peer = c.max_get_avatar_per_peer;
  l.max_avatar_transfers = c.max_avatar_transfers;
  l.max_push_streams_per_peer = c.max_push_streams_per_peer;
  return l;
}

}  // namespace

struct Daemon::Parts {
  FaceModel model;
  std::optional<HeadDatabase> db;  // only for the methods that use it
  std::optional<ShapeReconstructor> regions;
  LandmarkFitter fitter;
  ShapeMethods shape;
  AvatarBuilder builder;
  AvatarTopology topology;
  DaemonStats stats;
  AvatarHub hub;
  Pipeline pipeline;
  HeadcastService service;
  std::unique_ptr<NatsPublisher> publisher;  // --publish only
  std::mutex shutdown_mutex;
  bool shut_down = false;

  Parts(const DaemonConfig& c, FaceModel m, std::optional<HeadDatabase> d, AvatarTextureFn texture,
        std::function<void(bool)> camera_state)
      : model(std::move(m)),
        db(std::move(d)),
        regions(db ? std::optional<ShapeReconstructor>(std::in_place, model, *db) : std::nullopt),
        fitter(make_landmark_fitter(model)),
        shape(regions ? ShapeMethods(*regions, fitter) : ShapeMethods(fitter)),
        builder(model, shape, builder_params(c, bool(texture))),
        topology(AvatarTopology::build(model)),
        hub(stats),
        pipeline(
            model, shape, topology,
            make_landmark_detector(parse_landmarker(c.landmarker), c.landmark_model),
            capture::open_frame_source(c.source.empty() ? default_source() : c.source,
                                       decode_limits(c)),
            hub, stats,
            pipeline_config(c, builder.textured() ? builder.slot_textures() : std::move(texture),
                            std::move(camera_state), &fitter)),
        service(model, topology, hub, pipeline, stats,
                c.token_file.empty() ? "" : read_token_file(c.token_file), service_limits(c)) {}
};

Daemon::Daemon(const DaemonConfig& config, AvatarTextureFn texture) {
  config.check();
  if (!config.out_dir.empty()) check_out_dir(config.out_dir);
  capture::set_capture_log_sink(&capture_to_log);
  FaceModel model = FaceModel::load_default();
  std::optional<HeadDatabase> db = database_for(config, model);
  // Health follows the camera: NOT_SERVING while no frame arrives, SERVING once back.
  // Called on the capture thread, which starts after server_ exists.
  auto camera_state = [this](bool ok) {
    if (!server_) return;
    server_->GetHealthCheckService()->SetServingStatus("", ok);
    server_->GetHealthCheckService()->SetServingStatus("headcast.v1.Headcast", ok);
  };
  parts_ = std::make_unique<Parts>(config, std::move(model), std::move(db), std::move(texture),
                                   camera_state);

  grpc::EnableDefaultHealthCheckService(true);
  // Reflection lists the whole API to anyone who asks (it answers without a token), so it
  // is opt-in. Health stays on without a token: load balancers probe it.
  if (config.reflection) grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  std::shared_ptr<grpc::ServerCredentials> creds = grpc::InsecureServerCredentials();
  if (!config.tls_cert.empty()) {
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back(
        {read_text_file(config.tls_key), read_text_file(config.tls_cert)});
    creds = grpc::SslServerCredentials(ssl);
  }
  grpc::ServerBuilder builder;
  // gRPC sets SO_REUSEPORT by default: a second daemon on the same port would then start
  // too and the kernel would split the clients between them without a word.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  if (!config.reflection) builder.SetOption(std::make_unique<WithoutReflection>());
  builder.AddListeningPort(config.listen, creds, &port_);
  builder.RegisterService(&parts_->service);
  // Frames up to 4x the push limit (at least 16 MiB) still arrive whole, so the handler
  // can answer them RESOURCE_EXHAUSTED in band and the stream goes on; only beyond that
  // does gRPC itself end the stream (also RESOURCE_EXHAUSTED).
  builder.SetMaxReceiveMessageSize(static_cast<int>(
      std::clamp<size_t>(4 * config.max_push_frame_bytes, size_t{16} << 20, size_t{1} << 30)));
  server_ = builder.BuildAndStart();
  if (!server_ || port_ == 0)
    throw Error("cannot listen on '" + config.listen + "': " + why_cannot_listen(config.listen));
  server_->GetHealthCheckService()->SetServingStatus("headcast.v1.Headcast", true);
  if (config.publish.enabled())
    parts_->publisher = std::make_unique<NatsPublisher>(
        config.publish, parts_->hub, parts_->model, parts_->topology,
        config.token_file.empty() ? "" : read_token_file(config.token_file), parts_->stats);
  if (!config.metrics.empty()) {
    Parts* parts = parts_.get();
    metrics_ = std::make_unique<MetricsServer>(config.metrics, [parts] {
      v1::Stats s;
      fill_stats(parts->stats, parts->pipeline.source_description(), &s);
      return prometheus_text(s);
    });
  }
  if (!config.http.empty())
    http_ = std::make_unique<http::WebServer>(
        http::WebServerConfig{config.http, config.tls_cert, config.tls_key, ""}, parts_->service);
  parts_->pipeline.start();
  if (config.give_up_after_s > 0)
    watchdog_ = std::thread([this, s = config.give_up_after_s] { watch_for_frames(s); });
  HC_LOG_INFO("listening on %s (port %d)%s%s; source %s", config.listen.c_str(), port_,
              config.tls_cert.empty() ? "" : ", TLS",
              config.token_file.empty() ? "" : ", token required",
              parts_->pipeline.source_description().c_str());
  if (config.focal_px > 0)
    HC_LOG_INFO("head pose: focal length %.0f px (--focal)", config.focal_px);
  else
    HC_LOG_INFO(
        "head pose: focal length assumed to be the frame width (a 53 degree horizontal "
        "field of view); --focal gives the camera's own");
}

Daemon::~Daemon() {
  {
    std::lock_guard<std::mutex> lock(watchdog_mutex_);
    watchdog_stop_ = true;
  }
  watchdog_cv_.notify_all();
  if (watchdog_.joinable()) watchdog_.join();
  shutdown();
}

// Frames pushed by a phone count as well: they replace the camera while they come.
void Daemon::watch_for_frames(double give_up_after_s) {
  using Clock = std::chrono::steady_clock;
  const auto limit = std::chrono::duration<double>(give_up_after_s);
  uint64_t last_count = parts_->stats.frames_captured;
  Clock::time_point last_frame = Clock::now();
  std::unique_lock<std::mutex> lock(watchdog_mutex_);
  while (!watchdog_cv_.wait_for(lock, std::chrono::milliseconds(200),
                                [this] { return watchdog_stop_; })) {
    const uint64_t count = parts_->stats.frames_captured;
    if (count != last_count) {
      last_count = count;
      last_frame = Clock::now();
    } else if (Clock::now() - last_frame > limit) {
      HC_LOG_ERROR("no frame for %.0f s (--give-up-after): giving up on %s", give_up_after_s,
                   parts_->pipeline.source_description().c_str());
      gave_up_ = true;
      lock.unlock();
      shutdown();
      return;
    }
  }
}

int Daemon::metrics_port() const { return metrics_ ? metrics_->port() : 0; }
int Daemon::http_port() const { return http_ ? http_->port() : 0; }

void Daemon::wait() { server_->Wait(); }

void Daemon::shutdown() {
  {
    std::lock_guard<std::mutex> lock(parts_->shutdown_mutex);
    if (parts_->shut_down) return;
    parts_->shut_down = true;
  }
  {
    std::lock_guard<std::mutex> lock(watchdog_mutex_);
    watchdog_stop_ = true;
  }
  watchdog_cv_.notify_all();
  HC_LOG_INFO("shutting down: finishing the live session");
  server_->GetHealthCheckService()->Shutdown();
  parts_->pipeline.stop();  // the live session's avatar is written before streams close
  if (parts_->publisher) parts_->publisher->stop();  // ... and published
  parts_->hub.shutdown();
  if (http_) http_->stop();  // after the hub: browser streams have had the final state
  if (metrics_) metrics_->stop();
  server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  HC_LOG_INFO("stopped");
}

}  // namespace headcast::service
