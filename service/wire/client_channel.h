#pragma once
// What every headcast.v1 client does first: a channel to ADDR (TLS when a CA file is
// given) and the bearer token on each call.
#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

namespace headcast::wire {

struct ClientOptions {
  std::string token_file;  // empty: $HEADCAST_TOKEN if set, else no token
  std::string tls_ca;      // PEM roots: connect with TLS
  std::string
      tls_server_name;  // with tls_ca: the name the certificate must carry (default: the host)
};

std::shared_ptr<grpc::Channel> make_channel(const std::string& address, const ClientOptions& o);
// A context with "authorization: Bearer <token>" if there is a token. Throws
// headcast::Error if the token file cannot be read.
std::unique_ptr<grpc::ClientContext> make_context(const ClientOptions& o);

}  // namespace headcast::wire
