// headcast push VIDEO --to ADDR: plays a video (or an image folder) into a headcastd's
// PushFrames at its own frame rate, as a phone app would, and reports the daemon's
// per-frame answers (refused frames are listed; the stream goes on).
#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "capture/frame_source.h"
#include "client/command_registry.h"
#include "core/common/error.h"
#include "headcast/v1/headcast.grpc.pb.h"
#include "service/wire/client_channel.h"

namespace headcast::cli {
namespace {

namespace v1 = headcast::v1;

struct PushOptions {
  std::string video, address;
  wire::ClientOptions client;
  int quality = 85;
  bool loop = false;
};

// A plain path plays as a real-time file (or image folder); a URI is used as given.
std::string source_uri(const PushOptions& o) {
  if (o.video.find(':') != std::string::npos) return o.video;
  const std::string q = std::string("?realtime=1") + (o.loop ? "&loop=1" : "");
  if (std::filesystem::is_directory(o.video)) return "images:" + o.video + (o.loop ? "?loop=1" : "");
  return "file:" + o.video + q;
}

void run_push(const PushOptions& o) {
  auto source = capture::open_frame_source(source_uri(o));
  auto stub = v1::Headcast::NewStub(wire::make_channel(o.address, o.client));
  auto ctx = wire::make_context(o.client);
  auto stream = stub->PushFrames(ctx.get());
  std::atomic<uint64_t> ok{0}, refused{0};
  std::thread acks([&] {
    v1::FrameAck ack;
    while (stream->Read(&ack)) {
      if (ack.code() == 0) {
        ++ok;
      } else {
        ++refused;
        std::fprintf(stderr, "headcast: frame %llu refused (code %d): %s\n",
                     static_cast<unsigned long long>(ack.sequence()), ack.code(), ack.message().c_str());
      }
    }
  });
  uint64_t sent = 0;
  capture::Frame f;
  while (!source->finished()) {
    if (!source->read(f, std::chrono::milliseconds(500))) continue;
    std::vector<uint8_t> jpeg;
    if (!cv::imencode(".jpg", f.bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, o.quality})) continue;
    v1::PushedFrame msg;
    msg.set_jpeg(jpeg.data(), jpeg.size());
    msg.set_sequence(f.sequence);
    msg.set_timestamp_us(f.timestamp_us);
    if (!stream->Write(msg)) break;  // the daemon ended the call; Finish() says why
    ++sent;
  }
  stream->WritesDone();
  acks.join();
  const grpc::Status s = stream->Finish();
  std::printf("pushed %llu frames: %llu accepted, %llu refused\n", static_cast<unsigned long long>(sent),
              static_cast<unsigned long long>(ok.load()), static_cast<unsigned long long>(refused.load()));
  if (!s.ok()) throw Error("push: " + s.error_message() + " (code " + std::to_string(s.error_code()) + ")");
}

CommandRegistrar registrar([](CLI::App& app) {
  auto o = std::make_shared<PushOptions>();
  auto* cmd = app.add_subcommand("push", "Play a video into a headcastd as its camera (PushFrames), like a phone");
  cmd->add_option("video", o->video, "Video file, image folder or frame-source URI")->required();
  cmd->add_option("--to", o->address, "headcastd address, host:port")->required();
  cmd->add_option("--token-file", o->client.token_file, "Bearer token file (default: $HEADCAST_TOKEN)");
  cmd->add_option("--tls-ca", o->client.tls_ca, "PEM CA certificates: connect with TLS");
  cmd->add_option("--quality", o->quality, "JPEG quality")->check(CLI::Range(10, 100))->capture_default_str();
  cmd->add_flag("--loop", o->loop, "Play the video again and again (until interrupted)");
  cmd->callback([o] { run_push(*o); });
});

}  // namespace
}  // namespace headcast::cli
