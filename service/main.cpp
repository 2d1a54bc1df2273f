// headcastd: the kiosk daemon. Reads a camera, reconstructs whoever stands in front of it
// and streams every improvement to subscribed clients over gRPC (headcast.v1).
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <thread>

#include "core/common/error.h"
#include "service/daemon.h"
#include "service/log.h"
#include "service/nats/nats_flags.h"

namespace {

// SIGTERM/SIGINT are waited for by a thread with sigwait (not a handler): shutting down
// takes locks and joins threads, which a signal handler must not do.
void block_signals(sigset_t& set) {
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGUSR1);                   // wakes the waiter when the daemon stops by itself
  pthread_sigmask(SIG_BLOCK, &set, nullptr);  // before any thread starts: all inherit it
}

// The flags, from the same table as the config file's keys (daemon_config.h), each with
// its default in --help.
void add_options(CLI::App& app, headcast::service::DaemonConfig& c) {
  for (const headcast::service::DaemonOption& o : headcast::service::daemon_options()) {
    const std::string name = std::string("--") + o.flag;
    std::visit(
        [&](auto member) {
          using T = std::remove_reference_t<decltype(c.*member)>;
          if constexpr (std::is_same_v<T, bool>) {
            app.add_flag(name, c.*member, o.help);
          } else {
            CLI::Option* opt = app.add_option(name, c.*member, o.help);
            if constexpr (std::is_same_v<T, std::string>) {
              if (!(c.*member).empty()) opt->capture_default_str();
            } else {
              opt->capture_default_str();
            }
          }
        },
        o.field);
  }
}

}  // namespace

int main(int argc, char** argv) {
  // glibc gives each of up to 8 x cores threads its own malloc arena; gRPC's sync server
  // runs a thread per busy call, so a burst of 100 GetAvatar calls spread chunk buffers over
  // 16 arenas, and the freed memory stayed resident between bursts (tests/soak,
  // get_avatar_burst). Two arenas keep it compact; the threads rarely contend on malloc.
  mallopt(M_ARENA_MAX, 2);
  using headcast::service::DaemonConfig;
  CLI::App app{"headcastd: live head reconstruction streamed to VR clients over gRPC"};
  DaemonConfig c;
  std::string config_file;
  bool verbose = false;
  app.add_option("--config", config_file,
                 "JSON config file: keys are the flags with '_' for '-' (out_dir, gone_timeout, "
                 "...); flags win");
  add_options(app, c);
  app.add_flag("-v,--verbose", verbose, "Debug logging");
  // A kiosk in a fleet (docs/DEPLOYMENT.md): publish everything to NATS JetStream.
  app.add_option("--publish", c.publish.nats.url, "Publish sessions to NATS JetStream at this URL (nats://host:4222)")
      ->group("Fleet");
  app.add_option("--kiosk", c.publish.kiosk, "This kiosk's name in the fleet (letters, digits, - and _)")->group("Fleet");
  app.add_option("--glb-bucket", c.publish.glb_bucket, "JetStream object store bucket for finished GLBs ('' for none)")
      ->group("Fleet");
  app.add_option("--glb-ttl", c.publish.glb_ttl_s, "Seconds a finished GLB stays in the bucket")->group("Fleet");
  app.add_option("--state-max-age", c.publish.state_max_age_s, "Seconds a session's state stays in the stream")
      ->group("Fleet");
  headcast::fleet::add_nats_flags(app, c.publish.nats, "Fleet");
  app.footer(
      "Logs: one line per event on stderr (UTC). Stop with SIGTERM/SIGINT: the live session is "
      "finished and written first. API: proto/headcast/v1/headcast.proto; see service/README.md.");
  try {
    // The config file first, so that flags given as well override its values.
    for (int i = 1; i + 1 < argc; ++i)
      if (std::string(argv[i]) == "--config") c.merge_json_file(argv[i + 1]);
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const headcast::Error& e) {
    std::fprintf(stderr, "headcastd: error: %s\n", e.what());
    return 1;
  }
  if (verbose) headcast::service::set_log_level(headcast::service::LogLevel::kDebug);
  headcast::service::route_grpc_log();
  headcast::service::route_ffmpeg_log();

  sigset_t signals;
  block_signals(signals);
  bool gave_up = false;
  try {
    headcast::service::Daemon daemon(c);
    std::printf("headcastd listening on port %d\n", daemon.port());
    std::fflush(stdout);
    std::thread waiter([&] {
      int sig = 0;
      sigwait(&signals, &sig);
      if (sig == SIGUSR1) return;  // our own wake-up after the daemon gave up on its camera
      HC_LOG_INFO("received %s", sig == SIGTERM ? "SIGTERM" : "SIGINT");
      daemon.shutdown();
    });
    daemon.wait();
    gave_up = daemon.gave_up();
    if (gave_up) pthread_kill(waiter.native_handle(), SIGUSR1);
    waiter.join();
  } catch (const headcast::Error& e) {
    std::fprintf(stderr, "headcastd: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "headcastd: internal error: %s\n", e.what());
    return 3;
  }
  return gave_up ? 1 : 0;
}
