#include "service/http/web_server.h"

#include "service/listen_address.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <openssl/err.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "service/error_boundary.h"
#include "service/headcast_service.h"
#include "service/http/connection.h"
#include "service/http/http_request.h"
#include "service/http/http_response.h"
#include "service/http/web_api.h"
#include "service/log.h"
#include "service/request_checks.h"

#ifndef HEADCAST_WEB_DIR
#define HEADCAST_WEB_DIR ""
#endif

namespace headcast::service::http {
namespace {

std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  if (e == 0) return "unknown OpenSSL error";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

std::string peer_name(const sockaddr_storage& a) {
  char host[INET6_ADDRSTRLEN] = "?";
  if (a.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&a);
    inet_ntop(AF_INET, &v4->sin_addr, host, sizeof host);
    return std::string("ipv4:") + host + ":" + std::to_string(ntohs(v4->sin_port));
  }
  const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&a);
  inet_ntop(AF_INET6, &v6->sin6_addr, host, sizeof host);
  return std::string("ipv6:[") + host + "]:" + std::to_string(ntohs(v6->sin6_port));
}

void set_timeouts(int fd, int seconds) {
  timeval tv{seconds, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
}

const char* content_type(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".proto") return "text/plain; charset=utf-8";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  return "application/octet-stream";
}

// Only plain names below the asset folder: no "..", no hidden files, nothing odd.
bool safe_asset_path(const std::string& p) {
  if (p.empty() || p.size() > 200 || p.find("..") != std::string::npos || p[0] == '/' ||
      p[0] == '.')
    return false;
  for (const char c : p)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' ||
          c == '/'))
      return false;
  return true;
}

}  // namespace

std::string web_asset_dir() {
  if (const char* e = std::getenv("HEADCAST_WEB_DIR"); e != nullptr && *e != '\0') return e;
  return HEADCAST_WEB_DIR;
}

WebServer::WebServer(const WebServerConfig& config, HeadcastService& service) : config_(config) {
  // OpenSSL writes with write(), not send(MSG_NOSIGNAL): a browser that closes a TLS
  // connection mid-write would otherwise kill the daemon with SIGPIPE.
  ::signal(SIGPIPE, SIG_IGN);
  if (config_.asset_dir.empty()) config_.asset_dir = web_asset_dir();
  if (!config_.tls_cert.empty()) {
    tls_ = SSL_CTX_new(TLS_server_method());
    if (tls_ == nullptr ||
        SSL_CTX_use_certificate_chain_file(tls_, config_.tls_cert.c_str()) != 1 ||
        SSL_CTX_use_PrivateKey_file(tls_, config_.tls_key.c_str(), SSL_FILETYPE_PEM) != 1 ||
        SSL_CTX_check_private_key(tls_) != 1) {
      const std::string why = openssl_error();
      if (tls_) SSL_CTX_free(tls_);
      throw Error("--http: cannot use --tls-cert '" + config_.tls_cert + "' / --tls-key '" +
                  config_.tls_key + "': " + why);
    }
    SSL_CTX_set_min_proto_version(tls_, TLS1_2_VERSION);
  }
  const std::string& a = config_.address;
  try {
    listen_fd_ = listen_tcp("--http", a, 64, port_);
  } catch (...) {
    if (tls_) SSL_CTX_free(tls_);
    throw;
  }
  if (::pipe2(wake_, O_CLOEXEC) != 0) throw Error("--http: cannot create a pipe");
  api_ = std::make_unique<WebApi>(service, [this] { return stop_.load(); });
  if (!std::filesystem::exists(std::filesystem::path(config_.asset_dir) / "kiosk.html"))
    HC_LOG_WARN(
        "--http: no pages in '%s' (build the headcast_web target; run "
        "`npm ci --prefix web` first): the API works, the pages answer 404",
        config_.asset_dir.c_str());
  accept_thread_ = std::thread([this] { accept_loop(); });
  const std::string host = a.substr(0, a.rfind(':'));  // as given ("[::1]" stays a URL host)
  HC_LOG_INFO("pages on %s://%s:%d/ (kiosk), /viewer, /phone", tls_ ? "https" : "http",
              host.empty() ? "0.0.0.0" : host.c_str(), port_);
}

WebServer::~WebServer() {
  stop();
  if (tls_) SSL_CTX_free(tls_);
}

void WebServer::stop() {
  if (stop_.exchange(true)) return;
  const char x = 'x';
  (void)!::write(wake_[1], &x, 1);
  if (accept_thread_.joinable()) accept_thread_.join();
  std::unique_lock<std::mutex> lock(mutex_);
  // Streams notice stop_ within their 200 ms wake-up; a thread blocked in a read or write
  // is woken by shutting its socket down.
  idle_.wait_for(lock, std::chrono::seconds(1), [this] { return active_ == 0; });
  for (const int fd : open_fds_) ::shutdown(fd, SHUT_RDWR);
  idle_.wait(lock, [this] { return active_ == 0; });
  ::close(listen_fd_);
  ::close(wake_[0]);
  ::close(wake_[1]);
}

void WebServer::accept_loop() {
  while (!stop_) {
    pollfd fds[2] = {{listen_fd_, POLLIN, 0}, {wake_[0], POLLIN, 0}};
    if (::poll(fds, 2, -1) < 0) continue;
    if (fds[1].revents) break;
    if (!(fds[0].revents & POLLIN)) continue;
    sockaddr_storage from{};
    socklen_t len = sizeof from;
    const int fd = ::accept4(listen_fd_, reinterpret_cast<sockaddr*>(&from), &len, SOCK_CLOEXEC);
    if (fd < 0) continue;
    const int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);  // small pose messages go at once
    set_timeouts(fd, 10);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (active_ >= kMaxConnections) {
        static const std::string busy =
            "HTTP/1.1 503 Service Unavailable\r\nContent-Type: text/plain\r\nConnection: close\r\n"
            "Content-Length: 52\r\n\r\n503: too many connections to headcastd; try again.\n";
        (void)!::send(fd, busy.data(), busy.size(), MSG_NOSIGNAL);
        ::close(fd);
        continue;
      }
      ++active_;
      open_fds_.insert(fd);
    }
    std::thread([this, fd, peer = peer_name(from)] {
      try {
        serve(fd, peer);
      } catch (...) {
        HC_LOG_WARN("http %s: %s", peer.c_str(),
                    describe_exception(std::current_exception()).c_str());
      }
      std::lock_guard<std::mutex> lock(mutex_);
      open_fds_.erase(fd);
      --active_;
      idle_.notify_all();
    }).detach();
  }
}

void WebServer::serve(int fd, std::string peer) {
  SSL* ssl = nullptr;
  if (tls_) {
    // A browser that speaks plain HTTP to the HTTPS port gets a sentence, not a reset.
    unsigned char first = 0;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 10000) <= 0 || ::recv(fd, &first, 1, MSG_PEEK) != 1) {
      ::close(fd);
      return;
    }
    if (first != 0x16) {  // not a TLS handshake record
      Connection plain(fd, nullptr, peer);
      respond_error(plain, 400, "this headcastd serves HTTPS: open https://, not http://");
      return;
    }
    ssl = SSL_new(tls_);
    SSL_set_fd(ssl, fd);
    if (SSL_accept(ssl) != 1) {
      HC_LOG_DEBUG("http %s: TLS handshake failed: %s", peer.c_str(), openssl_error().c_str());
      SSL_free(ssl);
      ::close(fd);
      return;
    }
  }
  Connection c(fd, ssl, peer);
  std::string head;
  char buf[4096];
  size_t end;
  while ((end = head.find("\r\n\r\n")) == std::string::npos) {
    if (head.size() > kMaxRequestHead) {
      respond_error(
          c, 431, "the request head is larger than " + std::to_string(kMaxRequestHead) + " bytes");
      return;
    }
    const size_t n = c.read_some(buf, sizeof buf);
    if (n == 0) return;  // closed or timed out before a whole head came
    head.append(buf, n);
  }
  c.pending() = head.substr(end + 4);
  head.resize(end + 4);
  HttpRequest req;
  if (const ParseError e = parse_request_head(head, req); e.status != 0) {
    respond_error(c, e.status, e.message);
    return;
  }
  handle(c, req);
}

void WebServer::handle(Connection& c, const HttpRequest& req) {
  if (api_->handle(c, req)) return;
  if (req.method != "GET" && req.method != "HEAD") {
    respond_error(c, 405, "only GET is served here");
    return;
  }
  serve_file(c, req);
}

void WebServer::serve_file(Connection& c, const HttpRequest& req) {
  if (req.path == "/favicon.ico") {  // browsers ask; there is none
    respond(c, 204, "image/x-icon", "");
    return;
  }
  std::string rel;
  if (req.path == "/" || req.path == "/kiosk")
    rel = "kiosk.html";
  else if (req.path == "/viewer")
    rel = "viewer.html";
  else if (req.path == "/phone")
    rel = "phone.html";
  else if (req.path.rfind("/assets/", 0) == 0)
    rel = "assets/" + req.path.substr(8);
  if (rel.empty() || !safe_asset_path(rel)) {
    respond_error(
        c, 404,
        "no page '" + quote(req.path) + "' (pages: / the kiosk, /viewer?session=ID, /phone)");
    return;
  }
  const std::filesystem::path file = std::filesystem::path(config_.asset_dir) / rel;
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    respond_error(c, 404,
                  "'" + quote(req.path) + "' is not here (assets: '" + config_.asset_dir +
                      "'; build the headcast_web target after `npm ci --prefix web`)");
    return;
  }
  std::ostringstream body;
  body << in.rdbuf();
  respond(c, 200, content_type(rel), req.method == "HEAD" ? "" : body.str());
}

}  // namespace headcast::service::http
