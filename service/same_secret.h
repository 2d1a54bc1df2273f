#pragma once
// Equal-time comparison of a presented token with the expected one: the time taken does
// not tell an attacker how much of a guess was right. The daemon and the relay both use it.
#include <string>

namespace headcast::service {

inline bool same_secret(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

}  // namespace headcast::service
