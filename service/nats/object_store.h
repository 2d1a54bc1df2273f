#pragma once
// A JetStream object store bucket on plain JetStream: libnats 3.4 (Debian 12) has no
// object store API, so this writes the layout of NATS's own object store (ADR-20) that the
// `nats` CLI and the Go / Python clients read:
//   stream OBJ_<bucket>, subjects $O.<bucket>.C.> (chunks) and $O.<bucket>.M.> (metadata)
//   chunks of 128 KiB on $O.<bucket>.C.<nuid>
//   one JSON ObjectInfo on $O.<bucket>.M.<base64url(name)>, published with
//   "Nats-Rollup: sub" so that only the newest version of a name stays
// Objects expire with the stream's max age (the bucket's TTL).
#include <nats/nats.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace headcast::fleet {

class ObjectStore {
 public:
  // Creates the bucket's stream if it is missing (an existing one is used as it is).
  // Throws headcast::Error if JetStream refuses.
  ObjectStore(jsCtx* js, std::string bucket, int64_t ttl_s);
  // Stores an object under `name` (replacing an older one). Throws Error on failure.
  void put(const std::string& name, const std::vector<uint8_t>& bytes);
  // The object, or nullopt if there is none. Throws Error on a transport failure or an
  // object whose size or SHA-256 digest does not match its metadata.
  std::optional<std::vector<uint8_t>> get(const std::string& name, int64_t timeout_ms = 5000);
  void ensure_stream();

  static std::string base64url(const uint8_t* data,
                               size_t n);  // with '=' padding, as Go's URLEncoding

 private:
  jsCtx* js_;
  std::string bucket_, stream_;
  int64_t ttl_s_;
};

}  // namespace headcast::fleet
