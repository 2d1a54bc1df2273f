// The fleet options' checks, apart from the NATS client: the daemon's config parser (and
// its fuzz target, tests/fuzz) needs them without linking cnats or OpenSSL.
#include <cctype>

#include "core/common/error.h"
#include "service/nats/fleet_subjects.h"
#include "service/nats/nats_connection.h"
#include "service/nats/nats_options.h"
#include "service/nats/publish_config.h"

namespace headcast::fleet {

bool is_subject_token(const std::string& s) {
  if (s.empty() || s.size() > 128) return false;
  for (char ch : s)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_')) return false;
  return true;
}

void NatsOptions::check() const {
  if (url.empty()) throw Error("NATS: no server URL");
  if (tls_cert.empty() != tls_key.empty())
    throw Error("NATS: give both --nats-tls-cert and --nats-tls-key, or neither");
  if (nkey_public.empty() != nkey_seed_file.empty())
    throw Error("NATS: an nkey user needs both --nats-nkey and --nats-nkey-seed");
  if (!user.empty() && !creds_file.empty())
    throw Error("NATS: give a user/password or a creds file, not both");
}

}  // namespace headcast::fleet

namespace headcast::service {

void PublishConfig::check() const {
  if (!enabled()) return;
  nats.check();
  if (kiosk.empty()) throw Error("--publish needs --kiosk NAME (the kiosk's name in the fleet)");
  if (!fleet::is_subject_token(kiosk))
    throw Error("kiosk name '" + kiosk + "': use letters, digits, - and _ only");
  if (!glb_bucket.empty() && !fleet::is_subject_token(glb_bucket))
    throw Error("GLB bucket '" + glb_bucket + "': use letters, digits, - and _ only");
  if (glb_ttl_s <= 0 || state_max_age_s <= 0) throw Error("NATS expiry times must be positive");
}

}  // namespace headcast::service
