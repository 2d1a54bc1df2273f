#pragma once
// One accepted TCP connection of the browser server, plain or TLS (OpenSSL), read and
// written by its own thread only (an SSL object is not for two threads).
#include <openssl/ssl.h>

#include <cstddef>
#include <string>

namespace headcast::service::http {

class Connection {
 public:
  // Takes ownership of fd; ssl (already accepted) may be null for plain HTTP.
  Connection(int fd, SSL* ssl, std::string peer);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  // Up to n bytes; 0 at the end of the stream or on an error (the connection is then done).
  size_t read_some(char* buf, size_t n);
  // Exactly n bytes, or false.
  bool read_exact(char* buf, size_t n);
  bool write_all(const char* data, size_t n);
  bool write_all(const std::string& s) { return write_all(s.data(), s.size()); }
  // True when a read would not block (data, the peer's close, or an error), within ms.
  bool readable(int timeout_ms);
  // Bytes read ahead of the request head that belong to what follows (a WebSocket frame).
  std::string& pending() { return pending_; }

  int fd() const { return fd_; }
  const std::string& peer() const { return peer_; }  // gRPC-style: "ipv4:127.0.0.1:5555"

 private:
  int fd_;
  SSL* ssl_;
  std::string peer_;
  std::string pending_;
};

}  // namespace headcast::service::http
