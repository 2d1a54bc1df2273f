#include "service/relay/relay.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include <fstream>
#include <sstream>

#include "core/common/binary_io.h"
#include "core/common/error.h"
#include "service/log.h"
#include "service/relay/relay_service.h"

namespace headcast::relay {
namespace {

}  // namespace

Relay::Relay(const RelayConfig& c) {
  if (c.tls_cert.empty() != c.tls_key.empty())
    throw Error("give both --tls-cert and --tls-key, or neither");
  nats_ = std::make_unique<fleet::NatsConnection>(c.nats, [this](bool up) {
    if (up) reconnected_ = true;
  });
  reconnected_ = false;  // the first connection needs no resubscription
  service_ = std::make_unique<RelayService>(*nats_, c.glb_bucket);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  std::shared_ptr<grpc::ServerCredentials> creds = grpc::InsecureServerCredentials();
  if (!c.tls_cert.empty()) {
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back({read_text_file(c.tls_key), read_text_file(c.tls_cert)});
    creds = grpc::SslServerCredentials(ssl);
  }
  grpc::ServerBuilder builder;
  builder.AddListeningPort(c.listen, creds, &port_);
  builder.RegisterService(service_.get());
  server_ = builder.BuildAndStart();
  if (!server_ || port_ == 0) throw Error("cannot listen on '" + c.listen + "'");
  const bool up = nats_->connected();
  server_->GetHealthCheckService()->SetServingStatus(up);
  server_->GetHealthCheckService()->SetServingStatus("headcast.v1.Headcast", up);
  watcher_ = std::thread([this] { watch_nats(); });
  HC_LOG_INFO("relay listening on %s (port %d)%s; NATS %s (%s)", c.listen.c_str(), port_,
              c.tls_cert.empty() ? "" : ", TLS", c.nats.url.c_str(),
              up ? "connected" : "not reachable yet");
}

Relay::~Relay() { shutdown(); }

bool Relay::nats_connected() const { return nats_->connected(); }

// Health follows the NATS connection (a load balancer then sends nobody to a relay that
// cannot serve), and after a reconnection every kiosk is followed anew. A thread of its
// own: cnats's callbacks must not block on JetStream requests.
void Relay::watch_nats() {
  bool serving = nats_->connected();
  while (!stopping_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const bool up = nats_->connected();
    if (up != serving && !stopping_) {
      server_->GetHealthCheckService()->SetServingStatus(up);
      server_->GetHealthCheckService()->SetServingStatus("headcast.v1.Headcast", up);
      HC_LOG_INFO("relay: health %s", up ? "SERVING (NATS connected)" : "NOT_SERVING (NATS lost)");
      serving = up;
    }
    if (up && reconnected_.exchange(false)) service_->resubscribe_all();
  }
}

void Relay::wait() { server_->Wait(); }

void Relay::shutdown() {
  if (stopping_.exchange(true)) return;
  if (watcher_.joinable()) watcher_.join();
  server_->GetHealthCheckService()->Shutdown();
  service_->shutdown();
  server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  HC_LOG_INFO("relay stopped");
}

}  // namespace headcast::relay
