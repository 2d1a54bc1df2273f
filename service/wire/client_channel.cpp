#include "service/wire/client_channel.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/common/error.h"

namespace headcast::wire {
namespace {

std::string read_all(const std::string& path, const char* what) {
  std::ifstream in(path);
  if (!in) throw Error(std::string("cannot read the ") + what + " '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string token(const ClientOptions& o) {
  std::string t;
  if (!o.token_file.empty()) t = read_all(o.token_file, "token file");
  else if (const char* env = std::getenv("HEADCAST_TOKEN")) t = env;
  const auto first = t.find_first_not_of(" \t\r\n"), last = t.find_last_not_of(" \t\r\n");
  return first == std::string::npos ? "" : t.substr(first, last - first + 1);
}

}  // namespace

std::shared_ptr<grpc::Channel> make_channel(const std::string& address, const ClientOptions& o) {
  grpc::ChannelArguments args;
  // Topology (~2 MB) and texture chunks (1 MiB) fit the default 4 MiB; allow headroom.
  args.SetMaxReceiveMessageSize(16 << 20);
  std::shared_ptr<grpc::ChannelCredentials> creds = grpc::InsecureChannelCredentials();
  if (!o.tls_ca.empty()) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = read_all(o.tls_ca, "CA file");
    creds = grpc::SslCredentials(ssl);
    if (!o.tls_server_name.empty()) args.SetSslTargetNameOverride(o.tls_server_name);
  }
  return grpc::CreateCustomChannel(address, creds, args);
}

std::unique_ptr<grpc::ClientContext> make_context(const ClientOptions& o) {
  auto ctx = std::make_unique<grpc::ClientContext>();
  const std::string t = token(o);
  if (!t.empty()) ctx->AddMetadata("authorization", "Bearer " + t);
  return ctx;
}

}  // namespace headcast::wire
