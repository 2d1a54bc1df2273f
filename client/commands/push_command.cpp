// headcast push VIDEO --to ADDR: plays a video (or an image folder) into a headcastd's
// PushFrames, as a phone app would: at the video's own frame rate (an image folder at
// --fps), never faster than --max-fps, and never faster than the daemon accepts: the
// daemon announces its rate limit when the call opens (service/wire/push_limits.h), so
// frames go out below it from the first one. An older daemon announces nothing; then the
// first frame it refuses as over its rate limit tells the limit (the ack names it).
// Progress on stderr (a bar on a terminal), a summary on stdout, and exit code 1 when any
// frame was refused.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "capture/ffmpeg_log.h"
#include "capture/frame_source.h"
#include "client/command_registry.h"
#include "client/commands/grpc_client.h"
#include "client/commands/progress.h"
#include "core/common/error.h"
#include "headcast/v1/headcast.grpc.pb.h"
#include "service/wire/push_limits.h"

namespace headcast::cli {
namespace {

namespace v1 = headcast::v1;
using Clock = std::chrono::steady_clock;

// Refusals printed one by one before they are only counted (the summary has them all).
constexpr int kRefusalsShown = 3;
// Below the daemon's limit by this factor: frames arrive with jitter.
constexpr double kRateMargin = 0.8;

struct PushOptions {
  std::string video, address;
  wire::ClientOptions client;
  int quality = 85;
  double fps = 10;     // image folders
  double max_fps = 0;  // 0: no cap of our own
  bool loop = false;
};

bool is_image_folder(const PushOptions& o) {
  return o.video.find(':') == std::string::npos && std::filesystem::is_directory(o.video);
}

bool is_video_file(const PushOptions& o) {
  return o.video.find(':') == std::string::npos && !is_image_folder(o);
}

// A plain path gives every frame of the video, paced here at the video's own timestamps
// (a loaded machine sends them late, never drops them: a test of the daemon sees the same
// frames every time); an image folder gives every still, paced here (--fps); a URI (a
// live camera or stream) is used as given, and its frames we are too slow for are skipped.
std::string source_uri(const PushOptions& o) {
  if (o.video.find(':') != std::string::npos) return o.video;
  if (is_image_folder(o)) return "images:" + o.video + (o.loop ? "?loop=1" : "");
  return "file:" + o.video + "?realtime=0" + (o.loop ? "&loop=1" : "");
}

// "frame dropped: over the rate limit of 5.000000 fps" -> 5; 0 if the message has none.
double rate_limit_in(const std::string& message) {
  const std::string key = "rate limit of ";
  const size_t at = message.find(key);
  return at == std::string::npos ? 0 : std::atof(message.c_str() + at + key.size());
}

// How long the first frame waits for the daemon's announced limits: a current daemon
// sends them at once; an older one sends none, and then this is the only delay.
constexpr auto kLimitsWait = std::chrono::seconds(2);

// What the acks said so far; written by the ack thread, read by the sender.
struct AckTally {
  std::atomic<uint64_t> accepted{0}, refused{0}, over_rate{0};
  std::atomic<double> daemon_fps{0};  // announced when the call opened, or named by a refusal
  std::atomic<bool> announced{false};  // the daemon announced its limits

  std::mutex mutex;
  std::condition_variable cv;
  bool metadata_seen = false;  // under mutex: the call's initial metadata arrived (or never will)
};

double metadata_number(const grpc::ClientContext& ctx, const char* key) {
  const auto& md = ctx.GetServerInitialMetadata();
  const auto it = md.find(key);
  if (it == md.end()) return 0;
  return std::atof(std::string(it->second.data(), it->second.size()).c_str());
}

void run_push(const PushOptions& o) {
  capture::route_ffmpeg_log([](const std::string& line) {
    std::fprintf(stderr, "headcast: ffmpeg: %s\n", line.c_str());
  });
  auto source = capture::open_frame_source(source_uri(o));
  auto stub = v1::Headcast::NewStub(wire::make_channel(o.address, o.client));
  auto ctx = wire::make_context(o.client);
  auto stream = stub->PushFrames(ctx.get());
  AckTally tally;
  std::mutex print_mutex;
  Progress progress;
  std::thread acks([&] {
    stream->WaitForInitialMetadata();  // before the first Read; the sender waits for this
    if (const double fps = metadata_number(*ctx, wire::kPushMaxFpsMetadata); fps > 0) {
      tally.daemon_fps = fps;
      tally.announced = true;
    }
    {
      std::lock_guard<std::mutex> lock(tally.mutex);
      tally.metadata_seen = true;
    }
    tally.cv.notify_all();
    v1::FrameAck ack;
    while (stream->Read(&ack)) {
      if (ack.code() == 0) {
        ++tally.accepted;
        continue;
      }
      const uint64_t n = ++tally.refused;
      if (const double limit = rate_limit_in(ack.message()); limit > 0) {
        ++tally.over_rate;
        tally.daemon_fps = limit;
      }
      if (n <= kRefusalsShown) {
        std::lock_guard<std::mutex> lock(print_mutex);
        progress.done();
        std::fprintf(stderr, "headcast: frame %llu refused (code %d): %s%s\n",
                     static_cast<unsigned long long>(ack.sequence()), ack.code(),
                     ack.message().c_str(),
                     n == kRefusalsShown ? " (further refusals are only counted)" : "");
      }
    }
  });
  uint64_t sent = 0;
  Clock::time_point last_sent{};
  const double own_fps =
      is_image_folder(o) ? (o.max_fps > 0 ? std::min(o.fps, o.max_fps) : o.fps) : o.max_fps;
  {
    std::unique_lock<std::mutex> lock(tally.mutex);
    tally.cv.wait_for(lock, kLimitsWait, [&] { return tally.metadata_seen; });
  }
  capture::Frame f;
  int64_t previous_timestamp_us = -1;
  while (!source->finished()) {
    // The slowest of our cap, the daemon's limit and (for a video file) the video's own
    // frame interval. A live source is read after the wait (its frame is fresh; the ones
    // we skip meanwhile are dropped, like a camera's); a file's frame is read first, for
    // its timestamp.
    double fps = own_fps;
    if (const double d = tally.daemon_fps; d > 0)
      fps = fps > 0 ? std::min(fps, d * kRateMargin) : d * kRateMargin;
    double interval_s = fps > 0 ? 1.0 / fps : 0.0;
    if (is_video_file(o)) {
      if (!source->read(f, std::chrono::milliseconds(500))) continue;
      if (previous_timestamp_us >= 0 && f.timestamp_us > previous_timestamp_us)
        interval_s = std::max(interval_s, 1e-6 * static_cast<double>(f.timestamp_us - previous_timestamp_us));
      previous_timestamp_us = f.timestamp_us;
    }
    if (interval_s > 0 && sent > 0)
      std::this_thread::sleep_until(last_sent + std::chrono::duration<double>(interval_s));
    if (!is_video_file(o) && !source->read(f, std::chrono::milliseconds(500))) continue;
    std::vector<uint8_t> jpeg;
    if (!cv::imencode(".jpg", f.bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, o.quality})) continue;
    v1::PushedFrame msg;
    msg.set_jpeg(jpeg.data(), jpeg.size());
    msg.set_sequence(f.sequence);
    msg.set_timestamp_us(f.timestamp_us);
    last_sent = Clock::now();
    if (!stream->Write(msg)) break;  // the daemon ended the call; Finish() says why
    ++sent;
    std::lock_guard<std::mutex> lock(print_mutex);
    progress.update("pushed " + std::to_string(sent) +
                    " frames: " + std::to_string(tally.accepted) + " accepted, " +
                    std::to_string(tally.refused) + " refused");
  }
  stream->WritesDone();
  acks.join();
  progress.done();
  const grpc::Status s = stream->Finish();
  std::printf("pushed %llu frames: %llu accepted, %llu refused\n",
              static_cast<unsigned long long>(sent),
              static_cast<unsigned long long>(tally.accepted.load()),
              static_cast<unsigned long long>(tally.refused.load()));
  if (const double d = tally.daemon_fps; tally.announced && d > 0 && (own_fps <= 0 || own_fps > d * kRateMargin))
    std::printf("paced to the daemon's rate limit of %.0f fps: frames went at %.1f fps at most\n", d,
                d * kRateMargin);
  if (tally.over_rate > 0)
    std::printf(
        "%llu over the daemon's rate limit of %.0f fps; later frames went at %.1f fps (--max-fps "
        "sets a lower rate from the start)\n",
        static_cast<unsigned long long>(tally.over_rate.load()), tally.daemon_fps.load(),
        tally.daemon_fps.load() * kRateMargin);
  std::fflush(stdout);
  if (!s.ok()) throw Error(grpc_error("push", s, o.client));
  if (tally.refused > 0)
    throw Error("push: the daemon refused " + std::to_string(tally.refused) + " of " +
                std::to_string(sent) + " frames");
}

CommandRegistrar registrar([](CLI::App& app) {
  auto o = std::make_shared<PushOptions>();
  auto* cmd = app.add_subcommand("push", "Play a video into a headcastd as its camera (PushFrames), like a phone");
  cmd->add_option("video", o->video, "Video file, image folder or frame-source URI")->required();
  cmd->add_option("--to", o->address, "headcastd address, host:port")->required();
  add_client_options(cmd, o->client);
  cmd->add_option("--quality", o->quality, "JPEG quality")->check(CLI::Range(10, 100))->capture_default_str();
  cmd->add_option("--fps", o->fps, "Frame rate of an image folder (every still is sent)")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  cmd->add_option("--max-fps", o->max_fps,
                  "Never push faster than this (default: the video's rate, below the "
                  "rate limit the daemon announces)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--loop", o->loop, "Play the video again and again (until interrupted)");
  cmd->footer(
      "Exit code: 0 when every frame was accepted, 1 when the daemon refused any (the summary says "
      "why) or the connection failed.");
  cmd->callback([o] { run_push(*o); });
});

}  // namespace
}  // namespace headcast::cli
