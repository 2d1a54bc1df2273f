#pragma once
// Requests from clients we do not control: identifiers are checked for length and
// characters before they are used or echoed, messages quote at most 64 characters of what
// a client sent, and each peer has a bound on its concurrent streams of each kind.
#include <cstddef>
#include <map>
#include <mutex>
#include <string>

namespace headcast::service {

constexpr size_t kMaxQuoted = 64;
constexpr size_t kMaxSessionIdLength = 64;  // ours are "20261213-023850-1": 17-25 characters

// At most kMaxQuoted characters of `s`, non-printable bytes as \xNN, and the full length
// when cut: "abc..." (16384 bytes).
std::string quote(const std::string& s);

enum class IdCheck { kOk, kTooLong, kBadCharacters };
// A session id may be up to kMaxSessionIdLength characters of [A-Za-z0-9._-].
IdCheck check_session_id(const std::string& id);

// "ipv4:127.0.0.1:5555" -> "ipv4:127.0.0.1": the port changes per connection, the host not.
std::string peer_host(const std::string& peer);

// Concurrent streams per peer host and kind. acquire() fails when the peer is at `limit`.
class PeerLimits {
 public:
  bool acquire(const std::string& kind, const std::string& host, int limit);
  void release(const std::string& kind, const std::string& host);
  int active(const std::string& kind, const std::string& host) const;

 private:
  mutable std::mutex mutex_;
  std::map<std::pair<std::string, std::string>, int> active_;
};

// Holds one stream slot for its lifetime.
class PeerSlot {
 public:
  PeerSlot(PeerLimits& limits, std::string kind, std::string host, int limit)
      : limits_(limits),
        kind_(std::move(kind)),
        host_(std::move(host)),
        held_(limits.acquire(kind_, host_, limit)) {}
  ~PeerSlot() {
    if (held_) limits_.release(kind_, host_);
  }
  PeerSlot(const PeerSlot&) = delete;
  PeerSlot& operator=(const PeerSlot&) = delete;
  bool held() const { return held_; }

 private:
  PeerLimits& limits_;
  std::string kind_, host_;
  bool held_;
};

}  // namespace headcast::service
