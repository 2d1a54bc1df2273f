#include "service/metrics_server.h"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fcntl.h>

#include <cerrno>
#include <cstring>

#include "core/common/error.h"
#include "service/error_boundary.h"
#include "service/listen_address.h"
#include "service/log.h"

namespace headcast::service {

MetricsServer::MetricsServer(const std::string& address, std::function<std::string()> render)
    : render_(std::move(render)) {
  listen_fd_ = listen_tcp("--metrics", address, 16, port_);
  if (::pipe2(wake_, O_CLOEXEC) != 0) {
    ::close(listen_fd_);
    throw Error("--metrics: cannot create a pipe");
  }
  thread_ = std::thread([this] { run(); });
  const std::string host = address.substr(0, address.rfind(':'));  // as given ("[::1]" stays a URL host)
  HC_LOG_INFO("metrics on http://%s:%d/metrics", host.empty() ? "0.0.0.0" : host.c_str(), port_);
}

MetricsServer::~MetricsServer() { stop(); }

void MetricsServer::stop() {
  if (stop_.exchange(true)) return;
  const char x = 'x';
  (void)!::write(wake_[1], &x, 1);
  if (thread_.joinable()) thread_.join();
  ::close(listen_fd_);
  ::close(wake_[0]);
  ::close(wake_[1]);
}

void MetricsServer::run() {
  while (!stop_) {
    pollfd fds[2] = {{listen_fd_, POLLIN, 0}, {wake_[0], POLLIN, 0}};
    if (::poll(fds, 2, -1) < 0) continue;
    if (fds[1].revents) break;
    if (!(fds[0].revents & POLLIN)) continue;
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    try {
      serve(fd);
    } catch (...) {
      HC_LOG_WARN("metrics: %s", describe_exception(std::current_exception()).c_str());
    }
    ::close(fd);
  }
}

void MetricsServer::serve(int fd) {
  // Read the request head (up to 8 KiB, 2 s); only its first line matters.
  std::string request;
  char buf[1024];
  while (request.find("\r\n\r\n") == std::string::npos && request.size() < 8192) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 2000) <= 0) return;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) return;
    request.append(buf, static_cast<size_t>(n));
  }
  const std::string line = request.substr(0, request.find("\r\n"));
  std::string status = "200 OK", type = "text/plain; version=0.0.4; charset=utf-8", body;
  if (line.rfind("GET /metrics ", 0) == 0 || line.rfind("GET /metrics?", 0) == 0) {
    body = render_();
  } else {
    status = "404 Not Found";
    type = "text/plain";
    body = "headcastd serves only GET /metrics here\n";
  }
  const std::string response = "HTTP/1.1 " + status + "\r\nContent-Type: " + type +
                               "\r\nContent-Length: " + std::to_string(body.size()) +
                               "\r\nConnection: close\r\n\r\n" + body;
  size_t sent = 0;
  while (sent < response.size()) {
    const ssize_t n = ::send(fd, response.data() + sent, response.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return;
    sent += static_cast<size_t>(n);
  }
}

}  // namespace headcast::service
