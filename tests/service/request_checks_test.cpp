#include <gtest/gtest.h>

#include "service/request_checks.h"

namespace headcast::service {
namespace {

TEST(Quote, CutsAt64CharactersAndSaysHowLongItWas) {
  const std::string id(16 * 1024, 'a');
  EXPECT_EQ(quote(id), std::string(64, 'a') + "... (16384 bytes)");
  EXPECT_EQ(quote("20261213-023850-1"), "20261213-023850-1");
  EXPECT_EQ(quote(std::string("a\nb\x01'", 5)), "a\\x0Ab\\x01\\x27");
}

TEST(SessionIds, OnlyShortIdsOfSafeCharactersPass) {
  EXPECT_EQ(check_session_id("20261213-023850-1"), IdCheck::kOk);
  EXPECT_EQ(check_session_id(std::string(64, 'x')), IdCheck::kOk);
  EXPECT_EQ(check_session_id(std::string(65, 'x')), IdCheck::kTooLong);
  EXPECT_EQ(check_session_id("../../etc/passwd"), IdCheck::kBadCharacters);
  EXPECT_EQ(check_session_id("a b"), IdCheck::kBadCharacters);
}

TEST(PeerLimits, CountPerHostAndKindAndFreeOnRelease) {
  EXPECT_EQ(peer_host("ipv4:127.0.0.1:54321"), "ipv4:127.0.0.1");
  EXPECT_EQ(peer_host("ipv6:[::1]:443"), "ipv6:[::1]");
  PeerLimits limits;
  {
    PeerSlot a(limits, "GetAvatar", "h1", 2), b(limits, "GetAvatar", "h1", 2);
    EXPECT_TRUE(a.held());
    EXPECT_TRUE(b.held());
    PeerSlot c(limits, "GetAvatar", "h1", 2);
    EXPECT_FALSE(c.held()) << "the third from one host";
    PeerSlot other_host(limits, "GetAvatar", "h2", 2), other_kind(limits, "PushFrames", "h1", 2);
    EXPECT_TRUE(other_host.held());
    EXPECT_TRUE(other_kind.held());
    EXPECT_EQ(limits.active("GetAvatar", "h1"), 2);
  }
  EXPECT_EQ(limits.active("GetAvatar", "h1"), 0);
  PeerSlot again(limits, "GetAvatar", "h1", 2);
  EXPECT_TRUE(again.held());
}

}  // namespace
}  // namespace headcast::service
