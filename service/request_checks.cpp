#include "service/request_checks.h"

#include <algorithm>
#include <cstdio>

namespace headcast::service {

std::string quote(const std::string& s) {
  std::string out;
  const size_t n = std::min(s.size(), kMaxQuoted);
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7F && c != '\\' && c != '\'') {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf;
    }
  }
  if (s.size() > kMaxQuoted) out += "... (" + std::to_string(s.size()) + " bytes)";
  return out;
}

IdCheck check_session_id(const std::string& id) {
  if (id.size() > kMaxSessionIdLength) return IdCheck::kTooLong;
  for (const char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.';
    if (!ok) return IdCheck::kBadCharacters;
  }
  return IdCheck::kOk;
}

std::string peer_host(const std::string& peer) {
  // ipv4:1.2.3.4:port, ipv6:[::1]:port, unix:/path (no port)
  if (peer.rfind("unix:", 0) == 0) return peer;
  const size_t colon = peer.rfind(':');
  const size_t scheme = peer.find(':');
  if (colon == std::string::npos || colon == scheme) return peer;
  return peer.substr(0, colon);
}

bool PeerLimits::acquire(const std::string& kind, const std::string& host, int limit) {
  std::lock_guard<std::mutex> lock(mutex_);
  int& n = active_[{kind, host}];
  if (limit > 0 && n >= limit) return false;
  ++n;
  return true;
}

void PeerLimits::release(const std::string& kind, const std::string& host) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = active_.find({kind, host});
  if (it == active_.end()) return;
  if (--it->second <= 0) active_.erase(it);
}

int PeerLimits::active(const std::string& kind, const std::string& host) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = active_.find({kind, host});
  return it == active_.end() ? 0 : it->second;
}

}  // namespace headcast::service
