#include "service/http/connection.h"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>

namespace headcast::service::http {

Connection::Connection(int fd, SSL* ssl, std::string peer)
    : fd_(fd), ssl_(ssl), peer_(std::move(peer)) {}

Connection::~Connection() {
  if (ssl_) {
    SSL_shutdown(ssl_);
    SSL_free(ssl_);
  }
  ::close(fd_);
}

size_t Connection::read_some(char* buf, size_t n) {
  if (!pending_.empty()) {
    const size_t k = std::min(n, pending_.size());
    std::memcpy(buf, pending_.data(), k);
    pending_.erase(0, k);
    return k;
  }
  if (ssl_) {
    const int r = SSL_read(ssl_, buf, static_cast<int>(std::min<size_t>(n, 1 << 30)));
    return r > 0 ? static_cast<size_t>(r) : 0;
  }
  const ssize_t r = ::recv(fd_, buf, n, 0);
  return r > 0 ? static_cast<size_t>(r) : 0;
}

bool Connection::read_exact(char* buf, size_t n) {
  size_t got = 0;
  while (got < n) {
    const size_t r = read_some(buf + got, n - got);
    if (r == 0) return false;
    got += r;
  }
  return true;
}

bool Connection::write_all(const char* data, size_t n) {
  size_t sent = 0;
  while (sent < n) {
    if (ssl_) {
      const int r =
          SSL_write(ssl_, data + sent, static_cast<int>(std::min<size_t>(n - sent, 1 << 30)));
      if (r <= 0) return false;
      sent += static_cast<size_t>(r);
    } else {
      const ssize_t r = ::send(fd_, data + sent, n - sent, MSG_NOSIGNAL);
      if (r <= 0) return false;
      sent += static_cast<size_t>(r);
    }
  }
  return true;
}

bool Connection::readable(int timeout_ms) {
  if (!pending_.empty() || (ssl_ && SSL_pending(ssl_) > 0)) return true;
  pollfd p{fd_, POLLIN, 0};
  return ::poll(&p, 1, timeout_ms) > 0;
}

}  // namespace headcast::service::http
