#pragma once
// headcastd --publish: the kiosk's place in a fleet (service/nats/nats_publisher.h).
#include <cstdint>
#include <string>

#include "service/nats/fleet_subjects.h"
#include "service/nats/nats_options.h"

namespace headcast::service {

struct PublishConfig {
  fleet::NatsOptions nats;  // nats.url empty: no publishing
  std::string kiosk;        // subject token: letters, digits, - and _
  std::string glb_bucket =
      fleet::kDefaultGlbBucket;         // object store bucket for finished GLBs ("": none)
  int64_t glb_ttl_s = 7 * 24 * 3600;    // how long finished GLBs are kept
  int64_t state_max_age_s = 24 * 3600;  // how long a session's state stays in the stream

  bool enabled() const { return !nats.url.empty(); }
  // Throws headcast::Error naming the problem (no kiosk name, a name unfit for a subject).
  void check() const;
};

}  // namespace headcast::service
