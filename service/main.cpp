// headcastd: the kiosk daemon. Reads a camera, reconstructs whoever stands in front of it
// and streams every improvement to subscribed clients over gRPC (headcast.v1).
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <thread>

#include "core/common/error.h"
#include "service/daemon.h"
#include "service/log.h"

namespace {

// SIGTERM/SIGINT are waited for by a thread with sigwait (not a handler): shutting down
// takes locks and joins threads, which a signal handler must not do.
void block_signals(sigset_t& set) {
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);  // before any thread starts: all inherit it
}

}  // namespace

int main(int argc, char** argv) {
  using headcast::service::DaemonConfig;
  CLI::App app{"headcastd: live head reconstruction streamed to VR clients over gRPC"};
  DaemonConfig c;
  std::string config_file;
  bool verbose = false;
  app.add_option("--config", config_file, "JSON config file (keys as the flags, with '_': out_dir, ...)");
  app.add_option("--source", c.source, "Camera URI (default: the bundled sample as a looping virtual camera)");
  app.add_option("--listen", c.listen, "gRPC address (host:port; port 0 picks one)");
  app.add_option("--db", c.db, "Head database cache (default: $HEADCAST_DB or data/cache/heads-217.hcdb)");
  app.add_option("--out-dir", c.out_dir, "Write each finished avatar here as <session>.glb");
  app.add_option("--token-file", c.token_file, "Require 'authorization: Bearer <token>' with this file's token");
  app.add_option("--tls-cert", c.tls_cert, "PEM certificate chain (with --tls-key)");
  app.add_option("--tls-key", c.tls_key, "PEM private key");
  app.add_option("--landmark-model", c.landmark_model, "dlib 68-point shape predictor file");
  app.add_option("--gone-timeout", c.gone_timeout_s, "Seconds without a face that end a session");
  app.add_option("--max-push-frame-bytes", c.max_push_frame_bytes, "Largest JPEG PushFrames accepts");
  app.add_option("--max-push-fps", c.max_push_fps, "Highest PushFrames frame rate");
  app.add_option("--texture-size", c.texture_size, "Face texture size in texels (0: no textures)");
  app.add_option("--method", c.method,
                 "Shape method: mean, regions, fit, regions-fit or robust-fit (default; docs/EVALUATION.md). "
                 "mean, regions and regions-fit load the head database (--db)");
  app.add_option(
      "--max-frame-pixels", c.max_frame_pixels,
      "Largest frame (width x height) from any source; larger ones are refused from their header");
  app.add_option("--out-max-files", c.out_max_files,
                 "Keep at most this many avatars in --out-dir (0: all)");
  app.add_option("--out-max-bytes", c.out_max_bytes,
                 "Keep at most this many bytes of avatars in --out-dir (0: all)");
  app.add_option("--max-subscribers-per-peer", c.max_subscribers_per_peer,
                 "Concurrent Subscribe streams per host");
  app.add_option("--max-get-avatar-per-peer", c.max_get_avatar_per_peer,
                 "Concurrent GetAvatar calls per host");
  app.add_option("--max-push-streams-per-peer", c.max_push_streams_per_peer,
                 "Concurrent PushFrames streams per host");
  app.add_flag("--reflection", c.reflection, "Serve gRPC server reflection (off by default)");
  app.add_option("--metrics", c.metrics,
                 "Serve Prometheus metrics over plain HTTP at host:port (e.g. 127.0.0.1:9464)");
  app.add_flag("-v,--verbose", verbose, "Debug logging");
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

  sigset_t signals;
  block_signals(signals);
  try {
    headcast::service::Daemon daemon(c);
    std::printf("headcastd listening on port %d\n", daemon.port());
    std::fflush(stdout);
    std::thread waiter([&] {
      int sig = 0;
      sigwait(&signals, &sig);
      HC_LOG_INFO("received %s", sig == SIGTERM ? "SIGTERM" : "SIGINT");
      daemon.shutdown();
    });
    daemon.wait();
    waiter.join();
  } catch (const headcast::Error& e) {
    std::fprintf(stderr, "headcastd: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "headcastd: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
