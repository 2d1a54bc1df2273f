#pragma once
// "host:port" for a listening TCP socket (host may be "[v6]"; empty host: every address),
// resolved with getaddrinfo as bind() wants it. Shared by the gRPC listener's start-up
// check (daemon.cpp), the browser server (http/web_server.cpp) and the metrics endpoint
// (metrics_server.cpp), so the three accept the same addresses and say the same things.
#include <netdb.h>

#include <string>

namespace headcast::service {

// The candidates to bind, in getaddrinfo's order (free with freeaddrinfo); nullptr with
// `why` set ("expected host:port", the resolver's message) if there are none.
addrinfo* resolve_listen_address(const std::string& address, std::string& why);

// A listening socket (SOCK_CLOEXEC, SO_REUSEADDR) on the first candidate of `address` that
// binds, and the port it got (the one asked for, or the kernel's pick for port 0). Throws
// headcast::Error naming `flag` and the address: "--metrics 'x': expected host:port",
// "--http: cannot listen on ':50080': address in use (is another headcastd running?)".
int listen_tcp(const std::string& flag, const std::string& address, int backlog, int& port);

}  // namespace headcast::service
