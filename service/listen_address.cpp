#include "service/listen_address.h"

#include <sys/socket.h>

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

}  // namespace headcast::service
