#pragma once
// headcastd --http ADDR: the browser pages (kiosk `/`, `/viewer`, `/phone`), their assets
// (copied from web/ and its pinned npm packages at build time, never fetched at run time)
// and the headcast.v1 calls over WebSockets (service/http/web_api.h). HTTPS with the
// daemon's --tls-cert/--tls-key, which a phone's browser needs for its camera.
//
// One thread per connection (at most kMaxConnections): each browser stream writes at its
// own pace from its own latest-wins slot of the hub, so a slow page never slows the camera
// or another client. Bad requests get a status and a sentence, never a crash.
#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include <openssl/ssl.h>

namespace headcast::service {
class HeadcastService;
}

namespace headcast::service::http {

class Connection;
struct HttpRequest;
class WebApi;

struct WebServerConfig {
  std::string address;            // host:port (port 0 picks one), [v6]:port
  std::string tls_cert, tls_key;  // both: HTTPS only
  std::string asset_dir;          // the pages and assets (default: web_asset_dir())
};

// Where the build put the pages and assets ($HEADCAST_WEB_DIR overrides it).
std::string web_asset_dir();

class WebServer {
 public:
  static constexpr int kMaxConnections = 64;
  // Binds (throws headcast::Error naming the address and why) and starts serving.
  WebServer(const WebServerConfig& config, HeadcastService& service);
  ~WebServer();
  int port() const { return port_; }
  // Stops accepting, ends every connection (streams close with 1001 "going away") and
  // waits for their threads. Idempotent.
  void stop();

 private:
  void accept_loop();
  void serve(int fd, std::string peer);
  void handle(Connection& c, const HttpRequest& req);
  void serve_file(Connection& c, const HttpRequest& req);

  WebServerConfig config_;
  std::unique_ptr<WebApi> api_;
  SSL_CTX* tls_ = nullptr;
  int listen_fd_ = -1, port_ = 0;
  int wake_[2] = {-1, -1};
  std::atomic<bool> stop_{false};
  std::thread accept_thread_;
  std::mutex mutex_;
  std::condition_variable idle_;
  std::set<int> open_fds_;  // to wake the connection threads on stop()
  int active_ = 0;
};

}  // namespace headcast::service::http
