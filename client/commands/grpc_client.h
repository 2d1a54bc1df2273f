#pragma once
// What every gRPC client command of `headcast` shares: the connection flags (--token-file,
// --tls-ca, --tls-server-name) and error messages that name the status and, where the
// cause is a common mistake (TLS on one side only, no daemon, no token), say what to do.
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <string>

#include "service/wire/client_channel.h"

namespace CLI {
class App;
}

namespace headcast::cli {

void add_client_options(CLI::App* cmd, wire::ClientOptions& o);

// "what: UNAVAILABLE: Socket closed (hint: ...)".
std::string grpc_error(const std::string& what, const grpc::Status& s,
                       const wire::ClientOptions& o);

// A context for a unary call, with the token and a deadline.
std::unique_ptr<grpc::ClientContext> unary_context(
    const wire::ClientOptions& o, std::chrono::seconds deadline = std::chrono::seconds(10));

}  // namespace headcast::cli
