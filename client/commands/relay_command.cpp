// headcast relay --nats URL --listen ADDR: a stateless gRPC front end for a fleet of
// kiosks. It serves headcast.v1 Subscribe, GetAvatar and ListSessions of every kiosk
// that publishes to the NATS server (headcastd --publish), so VR clients never hold a
// stream on a kiosk's own machine. A subcommand of `headcast` (as `headcast watch`): one
// binary to install on the edge; the server itself lives in service/relay/.
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <thread>

#include "client/command_registry.h"
#include "service/log.h"
#include "service/nats/nats_flags.h"
#include "service/relay/relay.h"

namespace headcast::cli {
namespace {

void run_relay(const relay::RelayConfig& c, bool verbose) {
  service::set_log_program("headcast-relay");
  if (verbose) service::set_log_level(service::LogLevel::kDebug);
  // SIGTERM/SIGINT are taken by a thread with sigwait: shutting down joins threads.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  relay::Relay r(c);
  std::printf("headcast relay listening on port %d\n", r.port());
  std::fflush(stdout);
  std::thread waiter([&] {
    int sig = 0;
    sigwait(&signals, &sig);
    HC_LOG_INFO("received %s", sig == SIGTERM ? "SIGTERM" : "SIGINT");
    r.shutdown();
  });
  r.wait();
  waiter.join();
}

CommandRegistrar registrar([](CLI::App& app) {
  auto c = std::make_shared<relay::RelayConfig>();
  auto verbose = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand(
      "relay", "Serve every kiosk of a fleet from NATS JetStream over gRPC (docs/DEPLOYMENT.md)");
  cmd->add_option("--nats", c->nats.url,
                  "NATS server URL(s), nats://host:4222 (comma-separated for a cluster)")
      ->required();
  cmd->add_option("--listen", c->listen, "gRPC address (host:port; port 0 picks one)")
      ->capture_default_str();
  cmd->add_option("--tls-cert", c->tls_cert, "PEM certificate chain for gRPC TLS (with --tls-key)");
  cmd->add_option("--tls-key", c->tls_key, "PEM private key");
  cmd->add_option("--glb-bucket", c->glb_bucket,
                  "Object store bucket the kiosks put finished GLBs in")
      ->capture_default_str();
  fleet::add_nats_flags(*cmd, c->nats);
  cmd->add_flag("-v,--verbose", *verbose, "Debug logging");
  cmd->callback([c, verbose] { run_relay(*c, *verbose); });
});

}  // namespace
}  // namespace headcast::cli
