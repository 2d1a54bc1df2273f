#include "client/commands/grpc_client.h"

#include <grpc/support/log.h>
#include <CLI/CLI.hpp>

#include <cstdlib>

namespace headcast::cli {
namespace {

bool contains(const std::string& text, const char* part) {
  return text.find(part) != std::string::npos;
}

const char* status_name(int c) {
  static const char* names[] = {"OK",
                                "CANCELLED",
                                "UNKNOWN",
                                "INVALID_ARGUMENT",
                                "DEADLINE_EXCEEDED",
                                "NOT_FOUND",
                                "ALREADY_EXISTS",
                                "PERMISSION_DENIED",
                                "RESOURCE_EXHAUSTED",
                                "FAILED_PRECONDITION",
                                "ABORTED",
                                "OUT_OF_RANGE",
                                "UNIMPLEMENTED",
                                "INTERNAL",
                                "UNAVAILABLE",
                                "DATA_LOSS",
                                "UNAUTHENTICATED"};
  return c >= 0 && c <= 16 ? names[c] : "?";
}

std::string hint(const grpc::Status& s, const wire::ClientOptions& o) {
  const std::string& m = s.error_message();
  const bool tls = !o.tls_ca.empty();
  if (s.error_code() == grpc::StatusCode::UNAUTHENTICATED)
    return "the daemon wants a token: --token-file FILE or $HEADCAST_TOKEN";
  if (s.error_code() != grpc::StatusCode::UNAVAILABLE) return "";
  // A plaintext client at a TLS daemon: the daemon closes the connection on the first
  // bytes, which gRPC reports as "Socket closed" (or a reset).
  if (!tls && (contains(m, "Socket closed") || contains(m, "Connection reset") ||
               contains(m, "Broken pipe")))
    return "does the daemon use TLS? then connect with --tls-ca CERT.pem (its certificate or CA)";
  if (tls && (contains(m, "andshake") || contains(m, "SSL") || contains(m, "ssl")))
    return "the TLS handshake failed: the daemon may be plaintext (leave out --tls-ca), or its "
           "certificate does not name this address (make one that does: scripts/make-cert.sh HOST; "
           "or --tls-server-name NAME)";
  if (contains(m, "Connection refused") || contains(m, "failed to connect"))
    return "is headcastd running and listening at this address?";
  return "";
}

// gRPC's own log lines ("E1217 ... Handshake failed ...") would only repeat, in another
// format, what the failed call's status says, which the commands report with a hint.
// $HEADCAST_GRPC_LOG=1 keeps them, for debugging.
void quiet_grpc_log(gpr_log_func_args*) {}
const bool grpc_log_quiet = [] {
  if (std::getenv("HEADCAST_GRPC_LOG") == nullptr) gpr_set_log_function(quiet_grpc_log);
  return true;
}();

}  // namespace

void add_client_options(CLI::App* cmd, wire::ClientOptions& o) {
  cmd->add_option("--token-file", o.token_file, "Bearer token file (default: $HEADCAST_TOKEN)");
  cmd->add_option("--tls-ca", o.tls_ca,
                  "Connect with TLS, trusting these PEM certificates (the daemon's own, e.g. from "
                  "scripts/make-cert.sh)");
  cmd->add_option(
      "--tls-server-name", o.tls_server_name,
      "With --tls-ca: the name the daemon's certificate must carry (default: the address's host)");
}

std::string grpc_error(const std::string& what, const grpc::Status& s,
                       const wire::ClientOptions& o) {
  std::string text = what + ": " + status_name(s.error_code()) + ": " + s.error_message();
  const std::string h = hint(s, o);
  if (!h.empty()) text += " (hint: " + h + ")";
  return text;
}

std::unique_ptr<grpc::ClientContext> unary_context(const wire::ClientOptions& o,
                                                   std::chrono::seconds deadline) {
  auto ctx = wire::make_context(o);
  ctx->set_deadline(std::chrono::system_clock::now() + deadline);
  return ctx;
}

}  // namespace headcast::cli
