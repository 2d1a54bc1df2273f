#pragma once
// "host:port" for a listening TCP socket (host may be "[v6]"; empty host: every address),
// resolved with getaddrinfo as bind() wants it. Shared by the gRPC listener's start-up
// check (daemon.cpp) and the browser server (http/web_server.cpp).
#include <netdb.h>

#include <string>

namespace headcast::service {

// The candidates to bind, in getaddrinfo's order (free with freeaddrinfo); nullptr with
// `why` set ("expected host:port", the resolver's message) if there are none.
addrinfo* resolve_listen_address(const std::string& address, std::string& why);

}  // namespace headcast::service
