#pragma once
// How to reach and log in to the fleet's NATS server, for the kiosk (--publish) and the
// relay alike.
#include <string>

namespace headcast::fleet {

struct NatsOptions {
  std::string url;                // nats://host:4222 (or tls://; several separated by ',')
  std::string user, password;     // user/password authentication (or in the URL: nats://u:p@host)
  std::string password_file;      // the password in a file (not on the command line)
  std::string creds_file;         // a .creds file (JWT + nkey seed), NATS decentralised auth
  std::string nkey_public;        // an nkey user: its public key (U...) ...
  std::string nkey_seed_file;     // ... and the file with its seed (SU...)
  std::string token;              // a server token (authorization { token: ... })
  std::string tls_ca;             // PEM CA file: verify the server (implies TLS)
  std::string tls_cert, tls_key;  // client certificate for mutual TLS
  bool tls = false;               // TLS with the system's roots

  // Throws headcast::Error on inconsistent settings (one of cert/key, nkey without seed).
  void check() const;
};

}  // namespace headcast::fleet
