#pragma once
// One NATS connection as both sides of the fleet use it (the kiosk's publisher and the
// relay): credentials and TLS from NatsOptions, endless reconnection in the background,
// and a callback on every connect / disconnect so that the owner can log, count the
// outage and (relay) flip its health status. cnats (libnats 3.4) runs these callbacks on
// its own threads; the owner must not block in them.
#include <nats/nats.h>

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>

#include "service/nats/nats_options.h"

namespace headcast::fleet {

// "nats: <status text>: <last error>", for logs and exceptions.
std::string nats_error(natsStatus s, const char* what);

class NatsConnection {
 public:
  // Called with true on (re)connection and false on a disconnection.
  using StateFn = std::function<void(bool connected)>;

  // Connects; when the server is not reachable yet it keeps trying in the background
  // (connected() stays false until it succeeds). Throws headcast::Error on settings the
  // server refuses (wrong credentials, bad TLS files): those never heal by retrying.
  NatsConnection(const NatsOptions& o, StateFn on_state);
  ~NatsConnection();
  NatsConnection(const NatsConnection&) = delete;
  NatsConnection& operator=(const NatsConnection&) = delete;

  natsConnection* get() const { return nc_; }
  jsCtx* js() const { return js_; }
  bool connected() const { return connected_.load(); }
  uint64_t outages() const { return outages_.load(); }
  const std::string& url() const { return url_; }

 private:
  static void on_connected(natsConnection* nc, void* self);
  static void on_disconnected(natsConnection* nc, void* self);
  // The last callback of a connection: cnats posts it (after the disconnection callback
  // that closing causes) to its own callback thread, so the destructor waits for it
  // before this object, which the callbacks use, is freed.
  static void on_closed(natsConnection* nc, void* self);
  void close_and_wait();

  std::string url_;
  StateFn on_state_;
  natsOptions* opts_ = nullptr;
  natsConnection* nc_ = nullptr;
  jsCtx* js_ = nullptr;
  std::atomic<bool> connected_{false}, closing_{false};
  std::atomic<uint64_t> outages_{0};
  std::mutex closed_mutex_;
  std::condition_variable closed_cv_;
  bool closed_ = false;  // under closed_mutex_
};

// Kiosk names and session ids become subject tokens: letters, digits, '-' and '_' only.
bool is_subject_token(const std::string& s);

}  // namespace headcast::fleet
