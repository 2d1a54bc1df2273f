#include "service/nats/nats_connection.h"

#include <cctype>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "service/log.h"

namespace headcast::fleet {


std::string nats_error(natsStatus s, const char* what) {
  std::string out = std::string("NATS ") + what + ": " + natsStatus_GetText(s);
  natsStatus last = NATS_OK;
  const char* text = nats_GetLastError(&last);
  if (text && *text && std::string(text) != natsStatus_GetText(s))
    out += std::string(" (") + text + ")";
  return out;
}

namespace {
void check_ok(natsStatus s, const char* what) {
  if (s != NATS_OK) throw Error(nats_error(s, what));
}
}  // namespace

NatsConnection::NatsConnection(const NatsOptions& o, StateFn on_state)
    : url_(o.url), on_state_(std::move(on_state)) {
  o.check();
  try {
    check_ok(natsOptions_Create(&opts_), "options");
    check_ok(natsOptions_SetURL(opts_, o.url.c_str()), "URL");
    std::string password = o.password;
    if (!o.password_file.empty()) {
      std::ifstream in(o.password_file);
      if (!in) throw Error("NATS: cannot read password file '" + o.password_file + "'");
      std::stringstream ss;
      ss << in.rdbuf();
      password = ss.str();
      while (!password.empty() && std::isspace(static_cast<unsigned char>(password.back())))
        password.pop_back();
    }
    if (!o.user.empty())
      check_ok(natsOptions_SetUserInfo(opts_, o.user.c_str(), password.c_str()), "user");
    if (!o.token.empty()) check_ok(natsOptions_SetToken(opts_, o.token.c_str()), "token");
    if (!o.creds_file.empty())
      check_ok(natsOptions_SetUserCredentialsFromFiles(opts_, o.creds_file.c_str(), nullptr),
               ("creds file '" + o.creds_file + "'").c_str());
    if (!o.nkey_public.empty())
      check_ok(natsOptions_SetNKeyFromSeed(opts_, o.nkey_public.c_str(), o.nkey_seed_file.c_str()),
               "nkey");
    if (o.tls || !o.tls_ca.empty() || !o.tls_cert.empty())
      check_ok(natsOptions_SetSecure(opts_, true), "TLS");
    if (!o.tls_ca.empty())
      check_ok(natsOptions_LoadCATrustedCertificates(opts_, o.tls_ca.c_str()),
               ("CA file '" + o.tls_ca + "'").c_str());
    if (!o.tls_cert.empty())
      check_ok(natsOptions_LoadCertificatesChain(opts_, o.tls_cert.c_str(), o.tls_key.c_str()),
               "client certificate");
    // Forever, every 250 ms: a kiosk outlives any NATS outage and catches up after it.
    check_ok(natsOptions_SetMaxReconnect(opts_, -1), "reconnect");
    check_ok(natsOptions_SetReconnectWait(opts_, 250), "reconnect wait");
    check_ok(natsOptions_SetTimeout(opts_, 2000), "timeout");
    // Nothing is buffered while disconnected: the state is republished whole afterwards.
    check_ok(natsOptions_SetReconnectBufSize(opts_, 0), "reconnect buffer");
    check_ok(natsOptions_SetPingInterval(opts_, 2000), "ping interval");
    check_ok(natsOptions_SetMaxPingsOut(opts_, 2), "pings");
    check_ok(natsOptions_SetDisconnectedCB(opts_, &NatsConnection::on_disconnected, this),
             "callback");
    check_ok(natsOptions_SetReconnectedCB(opts_, &NatsConnection::on_connected, this), "callback");
    check_ok(natsOptions_SetClosedCB(opts_, &NatsConnection::on_closed, this), "callback");
  } catch (...) {
    natsOptions_Destroy(opts_);
    throw;
  }
  // First without retrying, so that a refusal (wrong credentials, TLS) is an error now;
  // only an unreachable server makes it connect in the background.
  natsStatus s = natsConnection_Connect(&nc_, opts_);
  if (s == NATS_NO_SERVER) {
    natsOptions_SetRetryOnFailedConnect(opts_, true, &NatsConnection::on_connected, this);
    s = natsConnection_Connect(&nc_, opts_);
  }
  if (s == NATS_OK) {
    connected_ = true;
  } else if (s == NATS_NOT_YET_CONNECTED) {
    HC_LOG_WARN("NATS %s not reachable yet: working locally, retrying in the background",
                url_.c_str());
    outages_ = 1;
  } else {
    const std::string why = nats_error(s, ("connection to " + url_).c_str());
    close_and_wait();
    natsOptions_Destroy(opts_);
    throw Error(why);
  }
  jsOptions jo;
  jsOptions_Init(&jo);
  jo.Wait = 2000;
  if (natsStatus js = natsConnection_JetStream(&js_, nc_, &jo); js != NATS_OK) {
    const std::string why = nats_error(js, "JetStream context");
    close_and_wait();
    natsOptions_Destroy(opts_);
    throw Error(why);
  }
  if (connected_) HC_LOG_INFO("NATS connected to %s", url_.c_str());
}

NatsConnection::~NatsConnection() {
  jsCtx_Destroy(js_);
  close_and_wait();
  natsOptions_Destroy(opts_);
}

void NatsConnection::close_and_wait() {
  // No callback may reach the owner while it is being destroyed.
  closing_ = true;
  if (!nc_) return;
  // Closing posts the disconnection and closed callbacks to cnats' callback thread; one
  // that ran after this object is freed would read freed memory (seen as an abort at the
  // end of a fleet test under load). A connection closed already posts none.
  const bool was_closed = natsConnection_IsClosed(nc_);
  natsConnection_Close(nc_);
  if (!was_closed) {
    std::unique_lock<std::mutex> lock(closed_mutex_);
    if (!closed_cv_.wait_for(lock, std::chrono::seconds(10), [&] { return closed_; }))
      HC_LOG_WARN("NATS %s: the connection's closed callback did not come within 10 s", url_.c_str());
  }
  natsConnection_Destroy(nc_);
  nc_ = nullptr;
}

void NatsConnection::on_closed(natsConnection*, void* self) {
  auto* c = static_cast<NatsConnection*>(self);
  std::lock_guard<std::mutex> lock(c->closed_mutex_);
  c->closed_ = true;
  c->closed_cv_.notify_all();
}

void NatsConnection::on_connected(natsConnection*, void* self) {
  auto* c = static_cast<NatsConnection*>(self);
  if (c->closing_) return;
  c->connected_ = true;
  HC_LOG_INFO("NATS connected to %s (outages so far: %llu)", c->url_.c_str(),
              static_cast<unsigned long long>(c->outages_.load()));
  if (c->on_state_) c->on_state_(true);
}

void NatsConnection::on_disconnected(natsConnection*, void* self) {
  auto* c = static_cast<NatsConnection*>(self);
  if (c->closing_ || !c->connected_.exchange(false)) return;  // ours, or already counted
  ++c->outages_;
  HC_LOG_WARN("NATS connection to %s lost (outage %llu): working locally, reconnecting",
              c->url_.c_str(), static_cast<unsigned long long>(c->outages_.load()));
  if (c->on_state_) c->on_state_(false);
}

}  // namespace headcast::fleet
