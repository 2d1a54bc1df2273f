#pragma once
// The NATS command-line options, the same for headcastd --publish and headcast relay.
#include <CLI/CLI.hpp>

#include "service/nats/nats_options.h"

namespace headcast::fleet {

inline void add_nats_flags(CLI::App& app, NatsOptions& o, const char* group = "NATS") {
  app.add_option("--nats-user", o.user, "NATS user (with --nats-password-file)")->group(group);
  app.add_option("--nats-password-file", o.password_file, "File with the NATS user's password")
      ->group(group);
  app.add_option("--nats-creds", o.creds_file, "NATS .creds file (JWT and nkey seed)")
      ->group(group);
  app.add_option("--nats-nkey", o.nkey_public,
                 "NATS nkey user: its public key (with --nats-nkey-seed)")
      ->group(group);
  app.add_option("--nats-nkey-seed", o.nkey_seed_file, "File with the nkey user's seed")
      ->group(group);
  app.add_option("--nats-token", o.token, "NATS server token")->group(group);
  app.add_flag("--nats-tls", o.tls, "TLS to NATS with the system's CA roots")->group(group);
  app.add_option("--nats-tls-ca", o.tls_ca, "PEM CA file that signed the NATS server's certificate")
      ->group(group);
  app.add_option("--nats-tls-cert", o.tls_cert, "PEM client certificate for NATS (mutual TLS)")
      ->group(group);
  app.add_option("--nats-tls-key", o.tls_key, "PEM key of --nats-tls-cert")->group(group);
}

}  // namespace headcast::fleet
