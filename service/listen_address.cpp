#include "service/listen_address.h"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/common/error.h"

namespace headcast::service {

addrinfo* resolve_listen_address(const std::string& address, std::string& why) {
  const size_t colon = address.rfind(':');
  if (colon == std::string::npos) {
    why = "expected host:port";
    return nullptr;
  }
  std::string host = address.substr(0, colon);
  const std::string port = address.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  if (const int rc =
          getaddrinfo(host.empty() ? nullptr : host.c_str(), port.c_str(), &hints, &found);
      rc != 0) {
    why = gai_strerror(rc);
    return nullptr;
  }
  return found;
}

int listen_tcp(const std::string& flag, const std::string& address, int backlog, int& port) {
  std::string why;
  addrinfo* found = resolve_listen_address(address, why);
  if (found == nullptr) throw Error(flag + " '" + address + "': " + why);
  int listen_fd = -1;
  why = "no address";
  for (addrinfo* ai = found; ai != nullptr && listen_fd < 0; ai = ai->ai_next) {
    const int fd = ::socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC, ai->ai_protocol);
    if (fd < 0) continue;
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(fd, ai->ai_addr, ai->ai_addrlen) == 0 && ::listen(fd, backlog) == 0) {
      listen_fd = fd;
    } else {
      why = errno == EADDRINUSE ? "address in use (is another headcastd running?)"
                                : std::strerror(errno);
      ::close(fd);
    }
  }
  freeaddrinfo(found);
  if (listen_fd < 0) throw Error(flag + ": cannot listen on '" + address + "': " + why);
  sockaddr_storage bound{};
  socklen_t len = sizeof bound;
  ::getsockname(listen_fd, reinterpret_cast<sockaddr*>(&bound), &len);
  port = bound.ss_family == AF_INET
             ? ntohs(reinterpret_cast<sockaddr_in*>(&bound)->sin_port)
             : ntohs(reinterpret_cast<sockaddr_in6*>(&bound)->sin6_port);
  return listen_fd;
}

}  // namespace headcast::service
