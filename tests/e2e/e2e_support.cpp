#include "tests/e2e/e2e_support.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/database/head_database.h"
#include "core/render/head_render.h"
#include "core/model/face_model.h"

namespace headcast::e2e {
namespace fs = std::filesystem;

const std::string& scratch_dir() {
  static const std::string dir = [] {
    const fs::path p = fs::temp_directory_path() / ("headcast_e2e_" + std::to_string(::getpid()));
    fs::create_directories(p);
    static const std::string keep = p.string();
    // HEADCAST_E2E_KEEP=1 keeps the folder (the clip, logs, GLBs) for a look afterwards.
    if (!std::getenv("HEADCAST_E2E_KEEP")) std::atexit([] { std::error_code ec; fs::remove_all(keep, ec); });
    return p.string();
  }();
  return dir;
}

const FaceModel& model() {
  static const FaceModel m = FaceModel::load_default();
  return m;
}

const std::string& small_db_path() {
  static const std::string path = [] {
    const std::string p = scratch_dir() + "/heads-20.hcdb";
    HeadDatabase::build(model(), sample_database_heads(model(), 20, 217)).save(p);
    return p;
  }();
  return path;
}

const std::string& head_turn_clip() {
  static const std::string path = [] {
    const std::string p = scratch_dir() + "/head_turn.avi";
    // A head that is not in the database (another seed), like the bundled sample.
    const std::vector<float> head = sample_database_heads(model(), 1, 4242)[0].vertices;
    const std::vector<uint8_t> mask = visible_surface_mask(model());
    const cv::Vec3b wall(120, 110, 90);
    cv::VideoWriter out(p, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(640, 480));
    auto frame = [&](double yaw, double distance) {
      HeadRenderSetup s;
      s.width = 640;
      s.height = 480;
      s.horizontal_fov_deg = 40;
      s.distance_cm = distance;
      s.rotation.yaw_deg = yaw;
      s.options.background = wall;
      return render_head(model(), head, s, mask).image;
    };
    const cv::Mat far = frame(0, 80), near = frame(0, 55), left = frame(-30, 55), right = frame(30, 55);
    const cv::Mat empty(480, 640, CV_8UC3, cv::Scalar(wall[0], wall[1], wall[2]));
    for (const cv::Mat* m : {&far, &far, &near, &near, &left, &left, &left, &right, &right, &right}) out.write(*m);
    for (int i = 0; i < 8; ++i) out.write(empty);
    return p;
  }();
  return path;
}

service::DaemonConfig test_config() {
  service::DaemonConfig c;
  c.source = "file:" + head_turn_clip() + "?realtime=1&loop=1";
  c.listen = "127.0.0.1:0";
  c.db = small_db_path();
  c.gone_timeout_s = kTestGoneTimeoutS;
  c.texture_size = 512;  // the real texture pipeline, small enough for 2 shared cores
  return c;
}

std::string address(int port) { return "127.0.0.1:" + std::to_string(port); }

std::unique_ptr<v1::Headcast::Stub> stub(int port) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(16 << 20);
  return v1::Headcast::NewStub(grpc::CreateCustomChannel(address(port), grpc::InsecureChannelCredentials(), args));
}

int64_t unix_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

RecordingSubscriber::RecordingSubscriber(int port, std::chrono::milliseconds delay, const std::string& token)
    : stub_(stub(port)), delay_(delay) {
  if (!token.empty()) ctx_.AddMetadata("authorization", "Bearer " + token);
  thread_ = std::thread([this] { run(); });
}

RecordingSubscriber::~RecordingSubscriber() {
  cancel();
  if (thread_.joinable()) thread_.join();
}

void RecordingSubscriber::run() {
  v1::SubscribeRequest req;
  auto reader = stub_->Subscribe(&ctx_, req);
  v1::AvatarUpdate u;
  while (reader->Read(&u)) {
    Event e;
    e.kind = u.kind_case();
    e.session = u.session_id();
    e.bytes = u.ByteSizeLong();
    if (e.kind == v1::AvatarUpdate::kMesh) {
      e.version = u.mesh().version();
      e.latency_ms = (unix_us() - u.mesh().ready_unix_us()) / 1e3;
    } else if (e.kind == v1::AvatarUpdate::kStatus) {
      e.version = u.status().mesh_version();
      e.state = u.status().state();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      events_.push_back(e);
    }
    if (delay_.count() > 0) std::this_thread::sleep_for(delay_);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  status_ = reader->Finish();
  done_ = true;
}

std::vector<RecordingSubscriber::Event> RecordingSubscriber::events() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return events_;
}

std::vector<RecordingSubscriber::Event> RecordingSubscriber::events_of(const std::string& session) const {
  std::vector<Event> out;
  for (const Event& e : events())
    if (e.session == session) out.push_back(e);
  return out;
}

std::string RecordingSubscriber::wait_for_complete_session(std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    // Sessions whose first mesh update came after their topology and that finished.
    std::string candidate;
    bool seen_mesh = false, fresh = false;
    for (const Event& e : events()) {
      if (e.session != candidate) {
        candidate = e.session;
        seen_mesh = false;
        fresh = false;
      }
      if (e.kind == v1::AvatarUpdate::kStatus && e.version == 0 && !seen_mesh) fresh = true;
      if (e.kind == v1::AvatarUpdate::kMesh) seen_mesh = true;
      if (fresh && seen_mesh && e.kind == v1::AvatarUpdate::kStatus && e.state == v1::FINISHED) return candidate;
    }
    if (done_) return "";
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return "";
}

bool RecordingSubscriber::wait_for_finished(const std::string& session, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    for (const Event& e : events())
      if (e.session == session && e.kind == v1::AvatarUpdate::kStatus && e.state == v1::FINISHED) return true;
    if (done_) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

void RecordingSubscriber::cancel() { ctx_.TryCancel(); }

grpc::Status RecordingSubscriber::finish() {
  if (thread_.joinable()) thread_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

}  // namespace headcast::e2e

#include <nlohmann/json.hpp>

namespace headcast::e2e {

int run_command(const std::string& command, std::string& out) {
  out.clear();
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return -1;
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int gltf_validator_errors(const std::string& glb_path, std::string& log) {
  const std::string script = std::string(HEADCAST_TEST_SOURCE_DIR) + "/tools/gltf_validator/validate.js";
  run_command("node '" + script + "' '" + glb_path + "' 2>&1", log);
  const auto report = nlohmann::json::parse(log, nullptr, /*allow_exceptions=*/false);
  if (report.is_discarded() || !report.contains("issues")) return -1;
  return report["issues"]["numErrors"].get<int>();
}

}  // namespace headcast::e2e

#include <grpcpp/generic/generic_stub.h>

#include <future>

namespace headcast::e2e {

int health_status(int port, const std::string& service) {
  grpc::GenericStub generic(grpc::CreateChannel(address(port), grpc::InsecureChannelCredentials()));
  // HealthCheckRequest { string service = 1; } by hand.
  std::string req;
  if (!service.empty()) {
    req.push_back(0x0a);
    req.push_back(static_cast<char>(service.size()));
    req += service;
  }
  grpc::Slice slice(req);
  grpc::ByteBuffer request(&slice, 1), response;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  std::promise<grpc::Status> done;
  generic.UnaryCall(&ctx, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request, &response,
                    [&](grpc::Status s) { done.set_value(s); });
  if (!done.get_future().get().ok()) return -1;
  std::vector<grpc::Slice> slices;
  response.Dump(&slices);
  std::string bytes;
  for (const auto& s : slices) bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  // HealthCheckResponse { ServingStatus status = 1; }: 08 <status>; empty = UNKNOWN (0).
  return bytes.size() >= 2 && bytes[0] == 0x08 ? bytes[1] : 0;
}

}  // namespace headcast::e2e
