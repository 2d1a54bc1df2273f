#include "tests/fleet/fleet_support.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "tests/e2e/e2e_support.h"

extern char** environ;

namespace headcast::fleet_test {
namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int64_t now_us() { return e2e::unix_us(); }

bool port_open(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool ok = connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  close(fd);
  return ok;
}

}  // namespace

int free_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

bool nats_server_installed() {
  for (const char* p :
       {"/usr/sbin/nats-server", "/usr/bin/nats-server", "/usr/local/bin/nats-server"})
    if (access(p, X_OK) == 0) return true;
  return false;
}

std::string headcast_binary() { return std::string(HEADCAST_TEST_BINARY_DIR) + "/client/headcast"; }

Child::Child(const std::vector<std::string>& argv, const std::string& log_prefix)
    : out_path_(log_prefix + ".out"), err_path_(log_prefix + ".err") {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  if (posix_spawnp(&pid_, args[0], &fa, nullptr, args.data(), environ) != 0) pid_ = -1;
  posix_spawn_file_actions_destroy(&fa);
}

Child::~Child() {
  if (running()) kill_now();
}

bool Child::running() {
  if (pid_ <= 0 || status_ != -1) return false;
  int st = 0;
  if (waitpid(pid_, &st, WNOHANG) == pid_) {
    status_ = st;
    return false;
  }
  return true;
}

void Child::kill_now() {
  if (!running()) return;
  ::kill(pid_, SIGKILL);
  waitpid(pid_, &status_, 0);
}

int Child::wait(std::chrono::seconds timeout) {
  if (!wait_until([&] { return !running(); }, timeout)) {
    kill_now();
    return -1;
  }
  return WIFEXITED(status_) ? WEXITSTATUS(status_) : 128 + WTERMSIG(status_);
}

int Child::stop() {
  if (running()) ::kill(pid_, SIGTERM);
  return wait(std::chrono::seconds(10));
}

std::string Child::out() const { return slurp(out_path_); }
std::string Child::err() const { return slurp(err_path_); }

NatsServer::NatsServer(const std::string& user, const std::string& password)
    : port_(free_port()), user_(user), password_(password) {
  dir_ = e2e::scratch_dir() + "/nats-" + std::to_string(port_);
  std::filesystem::create_directories(dir_);
  std::ofstream(dir_ + "/nats.conf") << "max_payload: 8MB\n";
  start();
}

NatsServer::~NatsServer() {
  if (child_) child_->stop();
}

void NatsServer::start() {
  std::vector<std::string> argv = {
      "nats-server", "-js",           "-a", "127.0.0.1",        "-p", std::to_string(port_),
      "-sd",         dir_ + "/store", "-c", dir_ + "/nats.conf"};
  if (!user_.empty()) argv.insert(argv.end(), {"--user", user_, "--pass", password_});
  child_ = std::make_unique<Child>(argv, dir_ + "/server");
  wait_ready(std::chrono::seconds(20));
}

bool NatsServer::wait_ready(std::chrono::seconds timeout) {
  return wait_until([&] { return port_open(port_); }, timeout);
}

void NatsServer::kill_now() { child_->kill_now(); }

service::DaemonConfig kiosk_config(const std::string& nats_url, const std::string& kiosk) {
  service::DaemonConfig c = e2e::test_config();
  c.publish.nats.url = nats_url;
  c.publish.kiosk = kiosk;
  // For the kiosks without a camera of their own (images:<scratch>/no_camera: a wall).
  std::filesystem::create_directories(e2e::scratch_dir() + "/no_camera");
  cv::imwrite(e2e::scratch_dir() + "/no_camera/wall.png",
              cv::Mat(480, 640, CV_8UC3, cv::Scalar(120, 110, 90)));
  return c;
}

service::DaemonConfig pushed_kiosk_config(const std::string& nats_url, const std::string& kiosk) {
  service::DaemonConfig c = kiosk_config(nats_url, kiosk);
  c.source = "images:" + e2e::scratch_dir() + "/no_camera?fps=2&loop=1";
  return c;
}

std::unique_ptr<v1::Headcast::Stub> stub_at(const std::string& address) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(16 << 20);
  return v1::Headcast::NewStub(
      grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args));
}

FleetSubscriber::FleetSubscriber(const std::string& address, const std::string& kiosk,
                                 const std::string& token, const std::string& session)
    : stub_(stub_at(address)), subscribed_us_(now_us()) {
  req_.set_kiosk(kiosk);
  req_.set_session_id(session);
  if (!token.empty()) ctx_.AddMetadata("authorization", "Bearer " + token);
  thread_ = std::thread([this] { run(); });
}

FleetSubscriber::~FleetSubscriber() {
  cancel();
  if (thread_.joinable()) thread_.join();
}

void FleetSubscriber::run() {
  auto reader = stub_->Subscribe(&ctx_, req_);
  v1::AvatarUpdate u;
  std::string parts;
  while (reader->Read(&u)) {
    const int64_t t = now_us();
    std::lock_guard<std::mutex> lock(mutex_);
    Session& s = sessions_[u.session_id()];
    switch (u.kind_case()) {
      case v1::AvatarUpdate::kTopology:
        s.topology = true;
        topology_rig_targets_.push_back(u.topology().expression_basis().targets_size());
        break;
      case v1::AvatarUpdate::kMesh:
        s.mesh_version = u.mesh().version();
        s.mesh_versions.push_back(u.mesh().version());
        if (u.mesh().ready_unix_us() >= subscribed_us_)
          latencies_.push_back((t - u.mesh().ready_unix_us()) / 1e3);
        break;
      case v1::AvatarUpdate::kTexture:
        if (u.texture().offset() == 0) parts.clear();
        parts += u.texture().data();
        if (u.texture().last() && parts.size() == u.texture().total_size())
          s.texture_versions[u.texture().material()] = u.texture().version();
        break;
      case v1::AvatarUpdate::kStatus:
        s.status_mesh_version = u.status().mesh_version();
        s.status_texture_version = u.status().texture_version();
        if (u.status().state() == v1::LIVE)
          s.live_seen = true;
        else
          s.finished = true;
        break;
      default:
        break;
    }
  }
  grpc::Status st = reader->Finish();
  std::lock_guard<std::mutex> lock(mutex_);
  status_ = st;
  done_ = true;
}

std::map<std::string, FleetSubscriber::Session> FleetSubscriber::sessions() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return sessions_;
}

std::vector<int> FleetSubscriber::topology_rig_targets() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return topology_rig_targets_;
}

std::vector<double> FleetSubscriber::latencies_ms() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latencies_;
}

void FleetSubscriber::cancel() { ctx_.TryCancel(); }

grpc::Status FleetSubscriber::finish() {
  if (thread_.joinable()) thread_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

}  // namespace headcast::fleet_test
