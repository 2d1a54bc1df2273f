// A kiosk follower shows each session once, from its first message to its end, and the
// next person's session after it (service/kiosk_follow.h).
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "service/kiosk_follow.h"

namespace headcast::service {
namespace {

SessionPtr view(const std::string& id, SessionState state = SessionState::kLive,
                const std::string& message = "") {
  auto v = std::make_shared<SessionView>();
  v->id = id;
  v->state = state;
  v->message = message;
  return v;
}

std::vector<std::string> ids(const std::vector<SessionPtr>& views) {
  std::vector<std::string> out;
  for (const SessionPtr& v : views) out.push_back(v->id);
  return out;
}

using Ids = std::vector<std::string>;

TEST(KioskFollow, FollowsOneSessionThroughItsChanges) {
  KioskFollow f;
  const SessionPtr a = view("a");
  EXPECT_EQ(ids(f.on_wake(a, {a})), Ids{"a"});
  const SessionPtr a2 = view("a", SessionState::kLive, "turn left");
  EXPECT_EQ(ids(f.on_wake(a2, {a2})), Ids{"a"});
  EXPECT_EQ(f.following(), "a");
}

// The overlap that re-sent topologies: a finishes its avatar while b has begun, and the two
// wake the follower in turn.
TEST(KioskFollow, AFinishingSessionIsShownToItsEndBeforeTheNextOne) {
  KioskFollow f;
  const SessionPtr a = view("a");
  ASSERT_EQ(ids(f.on_wake(a, {a})), Ids{"a"});
  const SessionPtr b = view("b");
  EXPECT_TRUE(f.on_wake(b, {a, b}).empty()) << "b waits while a is finishing";
  const SessionPtr a_final = view("a", SessionState::kLive, "final version");
  EXPECT_EQ(ids(f.on_wake(a_final, {a_final, b})), Ids{"a"});
  const SessionPtr a_done = view("a", SessionState::kFinished);
  const std::vector<SessionPtr> sent = f.on_wake(a_done, {a_done, b});
  ASSERT_EQ(ids(sent), (Ids{"a", "b"})) << "a's end, then b at once";
  EXPECT_EQ(sent[0]->state, SessionState::kFinished);
  EXPECT_EQ(f.following(), "b");
  // a's late change (its file written) does not take the follower back.
  const SessionPtr a_file = view("a", SessionState::kFinished, "finished");
  EXPECT_TRUE(f.on_wake(a_file, {a_file, b}).empty());
  const SessionPtr b2 = view("b", SessionState::kLive, "turn right");
  EXPECT_EQ(ids(f.on_wake(b2, {a_file, b2})), Ids{"b"});
}

// The slot keeps only the latest change: a's end can be overtaken by b's next change.
TEST(KioskFollow, AnOvertakenEndIsStillSentBeforeTheNextSession) {
  KioskFollow f;
  const SessionPtr a = view("a");
  ASSERT_EQ(ids(f.on_wake(a, {a})), Ids{"a"});
  const SessionPtr a_done = view("a", SessionState::kFinished);
  const SessionPtr b = view("b");
  const std::vector<SessionPtr> sent = f.on_wake(b, {a_done, b});
  ASSERT_EQ(ids(sent), (Ids{"a", "b"}));
  EXPECT_EQ(sent[0]->state, SessionState::kFinished);
}

TEST(KioskFollow, AFinishedSessionsEndIsSentOnceWhenTheNextOneBegins) {
  KioskFollow f;
  const SessionPtr a_done = view("a", SessionState::kFinished);
  ASSERT_EQ(ids(f.on_wake(a_done, {a_done})), Ids{"a"});
  const SessionPtr b = view("b");
  EXPECT_EQ(ids(f.on_wake(b, {a_done, b})), Ids{"b"}) << "a's end went out already";
}

TEST(KioskFollow, ALateJoinerStartsAtTheNewestWhenTheOneThatWokeItHasEnded) {
  KioskFollow f;
  const SessionPtr a_done = view("a", SessionState::kDiscarded);
  const SessionPtr b = view("b");
  EXPECT_EQ(ids(f.on_wake(a_done, {a_done, b})), Ids{"b"});
}

TEST(KioskFollow, AFollowedSessionThatLeftTheRecordsGivesWayToTheOneThatWoke) {
  KioskFollow f;
  const SessionPtr a = view("a");
  ASSERT_EQ(ids(f.on_wake(a, {a})), Ids{"a"});
  const SessionPtr c = view("c");
  EXPECT_EQ(ids(f.on_wake(c, {c})), Ids{"c"});
}

}  // namespace
}  // namespace headcast::service
